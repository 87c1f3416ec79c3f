// The fibers' outputs over MPI ranks: every rank owns some fibers of some groups (fiber_share);
// rank 0 gathers their positions (and forces) into the whole groups for what it writes (frames,
// the diagnostics' volumes, the checksum, checkpoints), and a checkpoint's markers, which hold
// every point, restore each rank's own. The checkpoint format is the one process's.
#pragma once
#include <numeric>
#include <vector>

#include "solver/ranks/slabs.hpp"
#include "solver/step/fiber_markers.hpp"
#include "solver/step/fiber_share.hpp"

namespace ff {

namespace ranks_detail {
inline int padded(int nf) { return (nf + lane_pad - 1) / lane_pad * lane_pad; }
}  // namespace ranks_detail

// Rank 0's whole groups up to date: X (and with_f, f* and the implicit coupling's corrections d)
// of every rank's fibers, a component at a time (rank 0 holds one more component of the points,
// not all). Collective.
// mine: this rank's groups (X brought up to date); whole: rank 0's; corrections: the groups
// carry d.
template <class T>
void gather_to_root(slabs& mp, const std::vector<fiber_group<T>>& mine, const fiber_share& sh,
                    std::vector<fiber_group<T>>& whole, const std::vector<group_init>& init,
                    bool corrections, bool with_f) {
  static std::vector<int> counts;  // kept: the torus's diagnostics gather every step
  static std::vector<T> out, all;
  counts.resize(mp.size());
  for (int c = 0; c < (with_f ? (corrections ? 9 : 6) : 3); ++c) {
    const bool f = c >= 3;  // f* (and d), with its padding lanes
    const auto pick = [&](auto& fg) -> auto& {
      auto& b = c >= 6 ? fg.d : f ? fg.f : fg.X;
      return c % 3 == 0 ? b.x : c % 3 == 1 ? b.y : b.z;
    };
    out.clear();
    for (const auto& fg : mine)
      for (int k = 0; k < fg.X.np; ++k)
        for (int l = 0; l < (f ? fg.f.ld : fg.X.nf); ++l)
          out.push_back(pick(fg)[size_t(k) * fg.X.ld + l]);
    for (int r = 0; r < mp.size(); ++r) {
      counts[r] = 0;
      for (const auto& p : sh.of[r])
        counts[r] += init[p.group].np * (f ? ranks_detail::padded(p.l1 - p.l0) : p.l1 - p.l0);
    }
    all.resize(mp.rank() == 0 ? size_t(std::accumulate(counts.begin(), counts.end(), 0L)) : 0);
    mp.gather(out.data(), mpi_count(out.size()), all.data(), counts);
    if (mp.rank() != 0) continue;
    size_t at = 0;
    for (int r = 0; r < mp.size(); ++r)
      for (const auto& p : sh.of[r]) {
        fiber_group<T>& w = whole[p.group];
        const int nl = f ? ranks_detail::padded(p.l1 - p.l0) : p.l1 - p.l0;
        for (int k = 0; k < w.X.np; ++k)
          for (int l = 0; l < nl; ++l, ++at)
            if (p.l0 + l < w.X.ld) pick(w)[size_t(k) * w.X.ld + p.l0 + l] = all[at];
      }
  }
  if (mp.rank() == 0)
    for (auto& w : whole) w.X.fill_padding();
}

// Rank 0: the markers of a checkpoint from the whole groups (in point order), as one process
// saves them.
template <class T>
void save_whole(const std::vector<fiber_group<T>>& whole, marker_state<T>& s) {
  s.x.clear(), s.y.clear(), s.z.clear(), s.point.clear(), s.f.clear();
  for (const auto& w : whole) {
    for (int k = 0; k < w.X.np; ++k)
      for (int l = 0; l < w.X.nf; ++l) {
        const size_t q = size_t(k) * w.X.ld + l;
        s.x.push_back(w.X.x[q]), s.y.push_back(w.X.y[q]), s.z.push_back(w.X.z[q]);
      }
    for (const auto* a : {&w.f.x, &w.f.y, &w.f.z, &w.d.x, &w.d.y, &w.d.z})  // (d: implicit)
      s.f.insert(s.f.end(), a->begin(), a->end());
  }
  s.point.resize(s.x.size());
  for (size_t p = 0; p < s.point.size(); ++p) s.point[p] = int(p);
}

// Every rank: its own points and f* (and d) from a checkpoint's markers (every point, any order),
// in point order (fiber_markers::restore, then fiber_major()).
template <class T>
marker_state<T> own_part(const fiber_share& sh, int rank, bool corrections,
                         const std::vector<group_init>& init, const marker_state<T>& s) {
  std::vector<int> slot(s.point.size());  // the marker of each point
  for (size_t m = 0; m < s.point.size(); ++m) slot[s.point[m]] = int(m);
  const int nb = corrections ? 6 : 3;  // f* (and d) of a group, a block of LD np each
  std::vector<size_t> offset(init.size()), foffset(init.size());  // points, f* values
  for (size_t g = 1; g < init.size(); ++g)
    offset[g] = offset[g - 1] + size_t(init[g - 1].nf) * init[g - 1].np,
    foffset[g] =
        foffset[g - 1] + nb * size_t(ranks_detail::padded(init[g - 1].nf)) * init[g - 1].np;
  marker_state<T> own;
  for (const auto& p : sh.of[rank]) {
    const group_init& gi = init[p.group];
    for (int k = 0; k < gi.np; ++k)
      for (int l = p.l0; l < p.l1; ++l) {
        const int m = slot[offset[p.group] + size_t(k) * gi.nf + l];
        own.x.push_back(s.x[m]), own.y.push_back(s.y[m]), own.z.push_back(s.z[m]);
      }
    const int LD = ranks_detail::padded(gi.nf), ld = ranks_detail::padded(p.l1 - p.l0);
    for (int c = 0; c < nb; ++c)
      for (int k = 0; k < gi.np; ++k)
        for (int l = 0; l < ld; ++l)
          own.f.push_back(
              p.l0 + l < LD
                  ? s.f[foffset[p.group] + size_t(c) * LD * gi.np + size_t(k) * LD + p.l0 + l]
                  : T(0));
  }
  own.point.resize(own.x.size());
  for (size_t q = 0; q < own.point.size(); ++q) own.point[q] = int(q);
  return own;
}

// Every rank's fibers' positions X into every rank's init (x, y, z of point k nf + l of each
// group), as one process has them: mine are this rank's groups (the pieces of sh, in order).
// Collective.
template <class T>
void gather_positions(slabs& mp, const std::vector<fiber_group<T>>& mine, const fiber_share& sh,
                      std::vector<group_init>& init) {
  std::vector<int> counts(mp.size(), 0);
  for (int r = 0; r < mp.size(); ++r)
    for (const auto& p : sh.of[r]) counts[r] += init[p.group].np * (p.l1 - p.l0);
  std::vector<double> out, all(std::accumulate(counts.begin(), counts.end(), std::size_t(0)));
  for (int c = 0; c < 3; ++c) {
    out.clear();
    for (const auto& fg : mine)
      for (int k = 0; k < fg.X.np; ++k)
        for (int l = 0; l < fg.X.nf; ++l) {
          const std::size_t q = std::size_t(k) * fg.X.ld + l;
          out.push_back(double(c == 0 ? fg.X.x[q] : c == 1 ? fg.X.y[q] : fg.X.z[q]));
        }
    mp.all_gather(out.data(), mpi_count(out.size()), all.data(), counts);
    std::size_t at = 0;
    for (int r = 0; r < mp.size(); ++r)
      for (const auto& p : sh.of[r]) {
        group_init& gi = init[p.group];
        std::vector<double>& v = c == 0 ? gi.x : c == 1 ? gi.y : gi.z;
        for (int k = 0; k < gi.np; ++k)
          for (int l = p.l0; l < p.l1; ++l) v[std::size_t(k) * gi.nf + l] = all[at++];
      }
  }
}

}  // namespace ff
