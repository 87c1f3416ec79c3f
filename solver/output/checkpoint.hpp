// Checkpoints: the solver's whole state between steps, with the scene and every parameter, a
// format version and a checksum; written atomically (temporary file, fsync, rename). Layout:
// "FFCKPT\0\0", u32 format version, u64 header length, the header (JSON), the arrays (u, the
// markers' x y z, their order, f*) in the run's precision, u64 FNV-1a of all before it.
#pragma once
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "solver/commands/run.hpp"
#include "solver/output/atomic_file.hpp"
#include "solver/output/shared_file.hpp"
#include "solver/output/summary.hpp"
#include "solver/ranks/ib_solver.hpp"
#include "solver/scene/scene.hpp"
#include "solver/store/plane_store.hpp"

namespace ff {

constexpr std::uint32_t checkpoint_version = 1;

// A checkpoint written piece by piece (a lattice in files never whole in memory): put() the
// payload's pieces, then close() adds the checksum, syncs and renames the file into place. Not
// closed (an error on the way): the temporary file goes, the older checkpoints stay.
class checkpoint_writer {
 public:
  checkpoint_writer(const std::filesystem::path& file, const nlohmann::json& header);
  void put(const void* p, std::size_t bytes);
  void close();

 private:
  atomic_file f_;
  std::uint64_t sum_;
};

// The bytes before a checkpoint's payload: magic, version, the header's length and the header.
std::string checkpoint_lead(const nlohmann::json& header);
// The bytes of a checkpoint around its header and payload (magic, version, checksum).
std::string checkpoint_bytes(const nlohmann::json& header, const std::string& payload);
// Checks magic, version, length and checksum; returns the header, the payload into `payload`.
// Throws input_error with the reason ("truncated", "corrupted", "format version").
nlohmann::json open_checkpoint(const std::filesystem::path& file, std::string& payload);
// The same from the file's bytes (name: the checkpoint's, for messages); the payload takes
// over their memory.
nlohmann::json parse_checkpoint(std::string bytes, const std::string& name, std::string& payload);

// The header's step, and a torus layer's volume at the first run's start (NaN if none).
int checkpoint_step(const nlohmann::json& header);
double initial_volume(const nlohmann::json& header, const char* layer);

// What a checkpoint says of where its run came from: the scene file (its fingerprint: it must
// not change before a restart), the --set overrides and the kernels.
struct checkpoint_origin {
  std::string scene_path, fingerprint;
  std::vector<std::string> sets;
  std::string kernels;
};
// The header of a checkpoint at `step` (write_checkpoint adds the sizes); vout, vin: a torus's
// layer volumes at the first run's start.
nlohmann::json checkpoint_header(const scene& sc, const step_config& cfg,
                                 const checkpoint_origin& from, int step, double vout, double vin);

// A checkpoint to resume from (run --restart): its header and payload.
struct resume_point {
  nlohmann::json header;
  std::string payload;
};

// --restart FILE: opens the checkpoint and takes from it the scene, its overrides, precision and
// kernels into `o`; the checkpoint must belong to the scene file as it is now (input_error).
resume_point open_restart(run_options& o);

// FNV-1a of a file's bytes, hex (the scene's fingerprint).
std::string file_fingerprint(const std::filesystem::path& file);

template <class A>
void append_array(std::string& out, const A& a) {
  out.append(reinterpret_cast<const char*>(a.data()), a.size() * sizeof(a[0]));
}
template <class A>
void take_array(const std::string& in, size_t& at, A& a, size_t count) {
  if (at + count * sizeof(a[0]) > in.size()) throw input_error("checkpoint: payload too short");
  a.resize(count);
  std::memcpy(a.data(), in.data() + at, count * sizeof(a[0]));
  at += count * sizeof(a[0]);
}

// The state of `s` and `header` (scene, parameters, step...) as a checkpoint file: the
// velocity plane by plane (from memory or the plane store), then the markers'.
template <class T>
void write_checkpoint(const std::filesystem::path& file, nlohmann::json header, ib_solver<T>& s) {
  marker_state<T> m;
  s.save_markers(m);
  const grid_shape& g = s.shape();
  header["format_version"] = checkpoint_version;
  header["precision"] = sizeof(T) == 8 ? "double" : "float";
  header["lattice_size"] = std::size_t(g.sz) * g.n;  // the whole lattice (a rank holds a slab)
  header["points"] = m.x.size();
  header["f_size"] = m.f.size();
  checkpoint_writer w(file, header);
  std::vector<T> plane(g.sz);
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < g.n; ++k)
      s.read_plane(c, k, plane.data()), w.put(plane.data(), g.sz * sizeof(T));
  auto put = [&](const auto& a) { w.put(a.data(), a.size() * sizeof(a[0])); };
  put(m.x), put(m.y), put(m.z), put(m.point), put(m.f);
  w.close();
}

// The same file under MPI (a collective call): every rank writes its planes of u at their
// offsets (pwrite), rank 0 the header and the markers (every rank's fibers, gathered); then the
// checksum runs through the ranks in the file's order, a plane in memory at a time.
template <class T>
void write_checkpoint_ranks(const std::filesystem::path& file, nlohmann::json header,
                            ib_solver<T>& s) {
  slabs& w = *s.mpi();
  const grid_shape& g = s.shape();
  s.gather_fibers(true);
  marker_state<T> m;
  if (w.rank() == 0) s.save_markers(m);
  header["format_version"] = checkpoint_version;
  header["precision"] = sizeof(T) == 8 ? "double" : "float";
  header["lattice_size"] = std::size_t(g.sz) * g.n;
  header["points"] = std::size_t(s.points());
  header["f_size"] = s.marker_f_size();
  const std::string lead = checkpoint_lead(header);  // rank 0's (its diagnostics are the run's)
  double len = double(lead.size());
  w.broadcast(len);
  const std::uint64_t pb = std::uint64_t(g.sz) * sizeof(T), L = std::uint64_t(len);
  const std::uint64_t markers = L + 3 * std::uint64_t(g.n) * pb;
  const auto at = [&](int c, int k) { return L + (std::uint64_t(c) * g.n + k) * pb; };
  shared_file f(w, file);
  std::vector<T> plane(g.sz);
  for (int c = 0; c < 3; ++c)  // the planes, in parallel
    for (int k = w.k0(); k < w.k1(); ++k)
      s.read_local_plane(c, k, plane.data()), f.write(plane.data(), pb, at(c, k));
  checksum sum;
  if (w.rank() == 0) f.write(lead.data(), lead.size(), 0), sum.add(lead.data(), lead.size());
  const int r = w.rank(), P = w.size();
  for (int c = 0; c < 3; ++c) {  // the checksum, in the file's order: rank after rank
    if (r != 0 || c != 0) sum.h = w.recv_word((r + P - 1) % P);
    for (int k = w.k0(); k < w.k1(); ++k)
      s.read_local_plane(c, k, plane.data()), sum.add(plane.data(), pb);
    w.send_word(sum.h, (r + 1) % P);
  }
  if (r == 0) {
    sum.h = w.recv_word(P - 1);
    std::uint64_t to = markers;
    const auto put = [&](const auto& a) {
      const std::size_t b = a.size() * sizeof(a[0]);
      f.write(a.data(), b, to), sum.add(a.data(), b), to += b;
    };
    put(m.x), put(m.y), put(m.z), put(m.point), put(m.f);
    f.write(&sum.h, 8, to);
  }
  f.commit();
}

// The state of a checkpoint into the solver it is for, checked against it (sizes, precision).
template <class T>
void read_state(const nlohmann::json& header, const std::string& payload, ib_solver<T>& s) {
  typename ib_solver<T>::state st;
  const std::string prec = sizeof(T) == 8 ? "double" : "float";
  if (header.value("precision", "") != prec)
    throw input_error("checkpoint is " + header.value("precision", "?") + ", not " + prec);
  if (header.value("lattice_size", size_t(0)) != size_t(s.shape().sz) * s.shape().n ||
      header.value("points", size_t(0)) != size_t(s.points()) ||
      header.value("f_size", size_t(0)) != s.marker_f_size())
    throw input_error("checkpoint does not fit the scene's lattice or fibers");
  size_t at = 0;
  const grid_shape& g = s.shape();
  std::vector<T> plane;
  const auto finite = [](const std::vector<T>& v, std::size_t from, std::size_t to, T bound) {
    for (std::size_t q = from; q < to; ++q)
      if (!(std::abs(v[q]) <= bound)) return false;  // NaN fails too
    return true;
  };
  const T huge = std::numeric_limits<T>::max();
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < g.n; ++k) {
      take_array(payload, at, plane, size_t(g.sz));
      for (int j = 0; j < g.n; ++j)
        if (!finite(plane, size_t(g.sy) * j, size_t(g.sy) * j + g.n, huge))
          throw input_error("checkpoint velocity is not finite (plane " + std::to_string(k) + ")");
      s.set_plane(c, k, plane.data());
    }
  for (auto* a : {&st.markers.x, &st.markers.y, &st.markers.z}) {
    take_array(payload, at, *a, size_t(s.points()));
    if (!finite(*a, 0, a->size(), T(1000)))  // markers wander periodically, never this far
      throw input_error("checkpoint marker positions are not finite or beyond |x| <= 1000");
  }
  take_array(payload, at, st.markers.point, size_t(s.points()));
  take_array(payload, at, st.markers.f, s.marker_f_size());
  if (!finite(st.markers.f, 0, st.markers.f.size(), huge))
    throw input_error("checkpoint fiber forces are not finite");
  if (at != payload.size()) throw input_error("checkpoint payload has trailing bytes");
  std::vector<char> seen(st.markers.point.size(), 0);
  for (int p : st.markers.point)
    if (p < 0 || p >= s.points() || seen[p]++)
      throw input_error("checkpoint marker order is not a permutation");
  s.restore_markers(st.markers);
  s.set_steps(checkpoint_step(header));  // the time of contractile laws and moving tethers
}

}  // namespace ff
