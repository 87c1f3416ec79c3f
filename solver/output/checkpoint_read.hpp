// A checkpoint into the solver it is for (run --restart): its sizes checked against the
// solver's, then the velocity plane by plane, each rank reading its own planes by offset (no
// rank holds more than a plane of the lattice besides its part), and the markers. The checksum
// runs through the ranks in the file's order as the writer's did (checkpoint.hpp), so a bit
// flipped anywhere is found; every refusal is agreed by the ranks (solver/ranks/errors.hpp).
#pragma once
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "solver/output/checkpoint.hpp"
#include "solver/output/summary.hpp"
#include "solver/ranks/errors.hpp"
#include "solver/ranks/ib_solver.hpp"

namespace ff {

namespace checkpoint_detail {
template <class T>
bool finite(const T* v, std::size_t n, T bound) {
  for (std::size_t q = 0; q < n; ++q)
    if (!(std::abs(v[q]) <= bound)) return false;  // NaN fails too
  return true;
}
}  // namespace checkpoint_detail

// The payload's sizes: the header's against the solver's and the file's (every rank alike).
template <class T>
void check_sizes(const checkpoint_source& src, const nlohmann::json& h, std::uint64_t at,
                 ib_solver<T>& s) {
  const std::string prec = sizeof(T) == 8 ? "double" : "float";
  if (h.value("precision", "") != prec)
    checkpoint_refused(src, "checkpoint is " + h.value("precision", "?") + ", not " + prec);
  const grid_shape& g = s.shape();
  if (h.value("lattice_size", size_t(0)) != size_t(g.sz) * g.n ||
      h.value("points", size_t(0)) != size_t(s.points()) ||
      h.value("f_size", size_t(0)) != s.marker_f_size())
    checkpoint_refused(src, std::string("checkpoint does not fit the scene's lattice or fibers") +
                                (h.value("format_version", 0) == 1
                                     ? " (a format-1 checkpoint reads its fiber files again: "
                                       "were they edited since?)"
                                     : ""));
  const std::uint64_t need = at + 3 * std::uint64_t(g.n) * g.sz * sizeof(T) +
                             std::uint64_t(s.points()) * (3 * sizeof(T) + sizeof(int)) +
                             std::uint64_t(s.marker_f_size()) * sizeof(T) + 8;
  if (src.size() < need) checkpoint_refused(src, "checkpoint: payload too short");
  if (src.size() > need) checkpoint_refused(src, "checkpoint payload has trailing bytes");
}

// The markers' section (every point) from `at`, hashed into sum on rank 0; its first problem
// into why.
template <class T>
void read_markers(const checkpoint_source& src, std::uint64_t at, int points, std::size_t f_size,
                  marker_state<T>& m, checksum* sum, std::string& why) {
  const auto take = [&](auto& a, std::size_t count) {
    a.resize(count);
    const std::size_t b = count * sizeof(a[0]);
    if (!src.read(a.data(), b, at) && why.empty()) why = "checkpoint: payload too short";
    if (sum) sum->add(a.data(), b);
    at += b;
  };
  take(m.x, points), take(m.y, points), take(m.z, points), take(m.point, points);
  take(m.f, f_size);
  for (const auto* a : {&m.x, &m.y, &m.z})  // markers wander periodically, never this far
    if (!checkpoint_detail::finite(a->data(), a->size(), T(1000)) && why.empty())
      why = "checkpoint marker positions are not finite or beyond |x| <= 1000";
  if (!checkpoint_detail::finite(m.f.data(), m.f.size(), std::numeric_limits<T>::max()) &&
      why.empty())
    why = "checkpoint fiber forces are not finite";
  std::vector<char> seen(m.point.size(), 0);
  for (int p : m.point)
    if ((p < 0 || p >= points || seen[p]++) && why.empty())
      why = "checkpoint marker order is not a permutation";
}

// The state of a checkpoint (payload from `at`) into the solver it is for. A collective call
// under MPI.
template <class T>
void read_state(const checkpoint_source& src, const nlohmann::json& h, std::uint64_t at,
                ib_solver<T>& s) {
  all_or_none([&] { check_sizes(src, h, at, s); });
  slabs* w = s.mpi();
  const int r = w ? w->rank() : 0, P = w ? w->size() : 1;
  const grid_shape& g = s.shape();
  const std::uint64_t pb = std::uint64_t(g.sz) * sizeof(T);
  std::string why;  // this rank's first problem
  checksum sum;
  std::vector<T> plane(g.sz);
  if (r == 0) {
    std::string lead(at, '\0');
    src.read(lead.data(), at, 0), sum.add(lead.data(), at);
  }
  for (int c = 0; c < 3; ++c) {  // in the file's order: component, then the ranks' planes
    if (P > 1 && (r != 0 || c != 0)) sum.h = w->recv_word((r + P - 1) % P);
    for (int k = 0; k < g.n; ++k) {
      if (!s.holds(k)) continue;
      if (!src.read(plane.data(), pb, at + (std::uint64_t(c) * g.n + k) * pb) && why.empty())
        why = "checkpoint: payload too short";
      sum.add(plane.data(), pb);
      for (int j = 0; j < g.n; ++j)
        if (!checkpoint_detail::finite(plane.data() + g.sy * j, g.n,
                                       std::numeric_limits<T>::max()) &&
            why.empty())
          why = "checkpoint velocity is not finite (plane " + std::to_string(k) + ")";
      s.set_plane(c, k, plane.data());
    }
    if (P > 1) w->send_word(sum.h, (r + 1) % P);
  }
  if (P > 1 && r == 0) sum.h = w->recv_word(P - 1);
  note_heap();  // (the planes read: none is held beyond the one in `plane`)
  marker_state<T> m;
  read_markers(src, at + 3 * std::uint64_t(g.n) * pb, s.points(), s.marker_f_size(), m,
               r == 0 ? &sum : nullptr, why);
  std::uint64_t stored = 0;
  const bool intact = r != 0 || (src.read(&stored, 8, src.size() - 8) && stored == sum.h);
  all_or_none([&] {  // rank 0's verdict on the checksum first: it explains any other problem
    if (!intact) throw input_error(src.name() + " is corrupted or truncated (checksum mismatch)");
  });
  all_or_none([&] {
    if (!why.empty()) throw input_error(why);
  });
  s.restore_markers(m);
  s.set_steps(checkpoint_step(h));  // the time of contractile laws and moving tethers
  if (auto* loads = s.sources()) {  // the loads' state (a checkpoint of the scene has it)
    const auto it = h.find("sources_state");
    all_or_none([&] {
      if (it == h.end() || (*it)["q"].size() != loads->size())
        checkpoint_refused(src, "checkpoint holds no state of the scene's [[sources]]");
    });
    loads->set_state({(*it)["q"].get<std::vector<double>>(),
                      (*it)["windkessel"].get<std::vector<double>>(),
                      it->value("at", std::vector<double>{})});  // (none: at their points' X^n)
  }
}

}  // namespace ff
