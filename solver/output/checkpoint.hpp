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
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "solver/output/atomic_file.hpp"
#include "solver/output/shared_file.hpp"
#include "solver/output/summary.hpp"
#include "solver/ranks/ib_solver.hpp"
#include "solver/scene/scene.hpp"
#include "solver/step/phases.hpp"
#include "solver/store/plane_store.hpp"

namespace ff {

// 2: the header holds the scene's text and its fiber files' (1: it named the scene file).
constexpr std::uint32_t checkpoint_version = 2;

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

// A checkpoint's bytes read by offset, never whole: a file (pread; every MPI rank opens it and
// reads its part), or bytes in memory (the fuzz target's). name: the checkpoint's, for messages.
class checkpoint_source {
 public:
  explicit checkpoint_source(const std::filesystem::path& file);  // input_error if unreadable
  checkpoint_source(std::string bytes, std::string name);
  ~checkpoint_source();
  checkpoint_source(const checkpoint_source&) = delete;
  checkpoint_source& operator=(const checkpoint_source&) = delete;
  std::uint64_t size() const { return size_; }
  // `bytes` bytes from offset `at` into p; false if the checkpoint has fewer (or a read fails).
  bool read(void* p, std::size_t bytes, std::uint64_t at) const;
  const std::string& name() const { return name_; }
  // Whether the checksum at the end is the FNV-1a of all before it (reads every byte once, a
  // chunk at a time).
  bool checksum_ok() const;

 private:
  int fd_ = -1;
  std::string bytes_, name_;
  std::uint64_t size_ = 0;
};

// Checks magic, version, the header's length and the header; returns the header, and where the
// payload starts into payload_at. Throws input_error with the reason ("truncated", "corrupted",
// "format version"); a header that does not read is refused as corrupted if the checksum says
// so (the payload's checksum is checked as it is read: read_state).
nlohmann::json read_checkpoint_header(const checkpoint_source& src, std::uint64_t& payload_at);
// The same, the checksum checked too (the whole file read once): the header of a checkpoint
// that a restart can read.
nlohmann::json verify_checkpoint(const std::filesystem::path& file);
// An error in a checkpoint's contents: the checksum mismatch it comes from if the checksum is
// wrong (a bit flipped, a file cut), else `why`.
[[noreturn]] void checkpoint_refused(const checkpoint_source& src, const std::string& why);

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

// A checkpoint to resume from (run --restart): its header, its bytes and where its payload
// starts.
struct resume_point {
  nlohmann::json header;
  std::shared_ptr<checkpoint_source> src;
  std::uint64_t payload_at = 0;
};

// FNV-1a of a file's bytes, hex (the scene's fingerprint).
std::string file_fingerprint(const std::filesystem::path& file);

// The header's sources_state: the loads' Q and P, the supports' centres.
inline nlohmann::json sources_header(const source_state& x) {
  return {{"q", x.q}, {"windkessel", x.wk}, {"at", x.at}};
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
  if (const auto* src = s.sources()) header["sources_state"] = sources_header(src->state());
  checkpoint_writer w(file, header);
  std::vector<T> plane(g.sz);
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < g.n; ++k)
      s.read_plane(c, k, plane.data()), w.put(plane.data(), g.sz * sizeof(T));
  auto put = [&](const auto& a) { w.put(a.data(), a.size() * sizeof(a[0])); };
  put(m.x), put(m.y), put(m.z), put(m.point), put(m.f);
  note_heap();
  w.close();
}

// The markers' section of a checkpoint in the one process's layout, put(bytes, count) in the
// file's order: x, y and z of every point (point k of fiber l of a group at k nf + l, group after
// group), the points' order (the identity: point order), the groups' f* (and d), padding lanes
// included. Under MPI a group's component at a time moves to rank 0 (a collective call).
template <class T, class Put>
void write_fiber_section(ib_solver<T>& s, Put&& put) {
  const std::vector<group_init>& gs = s.group_shapes();
  std::vector<T> row;
  for (int c = 0; c < 3; ++c)
    for (std::size_t g = 0; g < gs.size(); ++g) {
      const T* x = s.component(int(g), c);
      for (int k = 0; x && k < gs[g].np; ++k)
        put(x + std::size_t(k) * s.group_ld(int(g)), gs[g].nf * sizeof(T));
    }
  std::vector<int> order(std::size_t(s.points()));
  for (std::size_t p = 0; p < order.size(); ++p) order[p] = int(p);
  put(order.data(), order.size() * sizeof(int));
  for (std::size_t g = 0; g < gs.size(); ++g)
    for (int c = 3; c < (s.corrections() ? 9 : 6); ++c) {
      const T* f = s.component(int(g), c);
      if (f) put(f, std::size_t(gs[g].np) * s.group_ld(int(g)) * sizeof(T));
    }
}

// The same file under MPI (a collective call): every rank writes its planes of u at their
// offsets (pwrite), rank 0 the header and the markers (every rank's fibers gathered a group's
// component at a time); the checksum runs through the ranks in the file's order, a plane in
// memory at a time.
template <class T>
void write_checkpoint_ranks(const std::filesystem::path& file, nlohmann::json header,
                            ib_solver<T>& s) {
  slabs& w = *s.mpi();
  const grid_shape& g = s.shape();
  header["format_version"] = checkpoint_version;
  header["precision"] = sizeof(T) == 8 ? "double" : "float";
  header["lattice_size"] = std::size_t(g.sz) * g.n;
  header["points"] = std::size_t(s.points());
  header["f_size"] = s.marker_f_size();
  if (const auto* src = s.sources())  // (every rank's alike)
    header["sources_state"] = sources_header(src->state());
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
  if (r == 0) sum.h = w.recv_word(P - 1);
  std::uint64_t to = markers;
  const auto put = [&](const void* a, std::size_t b) {  // rank 0 writes the markers' section
    if (r == 0) f.write(a, b, to), sum.add(a, b), to += b;
  };
  write_fiber_section(s, put);  // (collective: a group's component at a time to rank 0)
  if (r == 0) f.write(&sum.h, 8, to);
  note_heap();
  f.commit();
}

}  // namespace ff
