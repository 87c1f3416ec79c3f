// Checkpoints: the solver's whole state between steps, with the scene and every parameter, a
// format version and a checksum; written atomically (temporary file, fsync, rename). Layout:
// "FFCKPT\0\0", u32 format version, u64 header length, the header (JSON), the arrays (u, the
// markers' x y z, their order, f*) in the run's precision, u64 FNV-1a of all before it.
#pragma once
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "solver/step/ib.hpp"
#include "solver/commands/run.hpp"
#include "solver/scene/scene.hpp"

namespace ff {

constexpr std::uint32_t checkpoint_version = 1;

// Writes `bytes` to `file` atomically: DIR/.NAME.tmp, fsync, rename, fsync of DIR.
void write_atomically(const std::filesystem::path& file, const std::string& bytes);

// The bytes of a checkpoint around its header and payload (magic, version, checksum).
std::string checkpoint_bytes(const nlohmann::json& header, const std::string& payload);
// Checks magic, version, length and checksum; returns the header, the payload into `payload`.
// Throws input_error with the reason ("truncated", "corrupted", "format version").
nlohmann::json open_checkpoint(const std::filesystem::path& file, std::string& payload);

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

// The state of `s` and `header` (scene, parameters, step...) as a checkpoint file.
template <class T>
void write_checkpoint(const std::filesystem::path& file, nlohmann::json header,
                      const typename ib_solver<T>::state& st) {
  header["format_version"] = checkpoint_version;
  header["precision"] = sizeof(T) == 8 ? "double" : "float";
  header["lattice_size"] = st.u[0].size();
  header["points"] = st.markers.x.size();
  header["f_size"] = st.markers.f.size();
  std::string payload;
  for (const auto& c : st.u) append_array(payload, c);
  for (const auto* a : {&st.markers.x, &st.markers.y, &st.markers.z}) append_array(payload, *a);
  append_array(payload, st.markers.point);
  append_array(payload, st.markers.f);
  write_atomically(file, checkpoint_bytes(header, payload));
}

// The state of a checkpoint, checked against the solver it is for (sizes and precision).
template <class T>
void read_state(const nlohmann::json& header, const std::string& payload, const ib_solver<T>& s,
                typename ib_solver<T>::state& st) {
  const std::string prec = sizeof(T) == 8 ? "double" : "float";
  if (header.value("precision", "") != prec)
    throw input_error("checkpoint is " + header.value("precision", "?") + ", not " + prec);
  if (header.value("lattice_size", size_t(0)) != size_t(s.shape().size()) ||
      header.value("points", size_t(0)) != size_t(s.points()) ||
      header.value("f_size", size_t(0)) != s.marker_f_size())
    throw input_error("checkpoint does not fit the scene's lattice or fibers");
  size_t at = 0;
  for (auto& c : st.u) take_array(payload, at, c, size_t(s.shape().size()));
  for (auto* a : {&st.markers.x, &st.markers.y, &st.markers.z})
    take_array(payload, at, *a, size_t(s.points()));
  take_array(payload, at, st.markers.point, size_t(s.points()));
  take_array(payload, at, st.markers.f, s.marker_f_size());
  if (at != payload.size()) throw input_error("checkpoint payload has trailing bytes");
  std::vector<char> seen(st.markers.point.size(), 0);
  for (int p : st.markers.point)
    if (p < 0 || p >= s.points() || seen[p]++)
      throw input_error("checkpoint marker order is not a permutation");
}

}  // namespace ff
