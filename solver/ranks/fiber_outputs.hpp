// The fibers' outputs over MPI ranks: every rank owns some fibers of some groups (fiber_share);
// rank 0 gathers what it writes (frames, the checksum, checkpoints) a group's component at a
// time, the diagnostics are reduced fiber by fiber, and a checkpoint's markers, which hold every
// point, restore each rank's own. The checkpoint format is the one process's.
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

// Component c of group g of every rank's fibers (c: 0..2 the positions X, 3..5 f*, 6..8 the
// implicit coupling's corrections d) to rank 0, in the group's own layout (point k of fiber l at
// k LD + l, LD the group's lane-padded width; f* and d with the padding lanes one process has),
// into out (empty elsewhere): one group's component at a time, rank 0 holds no more. mine: this
// rank's groups, the pieces of sh in order (X brought up to date). Collective.
template <class T>
void gather_component(slabs& mp, const std::vector<fiber_group<T>>& mine, const fiber_share& sh,
                      const std::vector<group_init>& shapes, int g, int c, std::vector<T>& out) {
  const bool f = c >= 3;  // f* (and d), with its padding lanes
  const auto pick = [&](const fiber_group<T>& fg) -> const aligned_vector<T>& {
    const fiber_block<T>& b = c >= 6 ? fg.d : f ? fg.f : fg.X;
    return c % 3 == 0 ? b.x : c % 3 == 1 ? b.y : b.z;
  };
  const int np = shapes[g].np, LD = ranks_detail::padded(shapes[g].nf);
  const auto width = [&](const fiber_share::piece& p) {
    return f ? ranks_detail::padded(p.l1 - p.l0) : p.l1 - p.l0;
  };
  static std::vector<T> send, all;  // kept: a checksum or a frame allocates nothing after the first
  static std::vector<int> counts;
  send.clear(), counts.assign(mp.size(), 0);
  const std::vector<fiber_share::piece>& mine_p = sh.of[mp.rank()];
  for (std::size_t i = 0; i < mine_p.size(); ++i)
    if (mine_p[i].group == g)
      for (int k = 0; k < np; ++k)
        for (int l = 0; l < width(mine_p[i]); ++l)
          send.push_back(pick(mine[i])[std::size_t(k) * mine[i].X.ld + l]);
  for (int r = 0; r < mp.size(); ++r)
    for (const auto& p : sh.of[r])
      if (p.group == g) counts[r] += np * width(p);
  all.resize(mp.rank() == 0 ? std::accumulate(counts.begin(), counts.end(), std::size_t(0)) : 0);
  mp.gather(send.data(), mpi_count(send.size()), all.data(), counts);
  out.clear();
  if (mp.rank() != 0) return;
  out.assign(std::size_t(np) * LD, T(0));
  std::size_t at = 0;
  for (int r = 0; r < mp.size(); ++r)
    for (const auto& p : sh.of[r])
      if (p.group == g)
        for (int k = 0; k < np; ++k)
          for (int l = 0; l < width(p); ++l, ++at)
            if (p.l0 + l < LD) out[std::size_t(k) * LD + p.l0 + l] = all[at];
}

// Fiber l of a group's points in double: x, then y, then z (np each).
template <class T>
void fiber_points(const fiber_group<T>& fg, int l, double* xyz) {
  const int np = fg.X.np;
  for (int k = 0; k < np; ++k) {
    const std::size_t q = std::size_t(k) * fg.X.ld + l;
    xyz[k] = double(fg.X.x[q]), xyz[np + k] = double(fg.X.y[q]),
    xyz[2 * np + k] = double(fg.X.z[q]);
  }
}

// fn(l, a, b, shift, v, fg, i) for every fiber l of group g, each on the rank that owns it: a its
// points (fiber_points), b fiber l + 1's (fiber 0's after the last, whose points start `shift`
// later: the layer's mesh closing, group_init::wrap_shift), v its nv values, fg the (sub-)group
// that holds it as its fiber i (its law, spacing, tethers); every fiber's values, in
// fiber order, into vals on rank 0 (w nullptr: one process, every fiber here). A fiber's
// neighbour of another rank comes with every piece's first fiber (to every rank). Collective.
template <class T, class F>
void fiber_values(slabs* w, const std::vector<fiber_group<T>>& mine, const fiber_share& sh,
                  const std::vector<group_init>& shapes, int g, int nv, F&& fn,
                  std::vector<double>& vals) {
  const int np = shapes[g].np, nf = shapes[g].nf, P = w ? w->size() : 1, me = w ? w->rank() : 0;
  static std::vector<double> first, all_first, mine_v, a, b;  // kept: every step's diagnostics
  static std::vector<int> counts;
  a.resize(3 * np), b.resize(3 * np);
  first.clear(), counts.assign(P, 0);
  for (std::size_t i = 0; i < sh.of[me].size(); ++i)
    if (sh.of[me][i].group == g)
      first.resize(first.size() + 3 * np), fiber_points(mine[i], 0, &first[first.size() - 3 * np]);
  for (int r = 0; r < P; ++r)
    for (const auto& p : sh.of[r]) counts[r] += p.group == g ? 3 * np : 0;
  all_first.resize(std::accumulate(counts.begin(), counts.end(), std::size_t(0)));
  if (w)
    w->all_gather(first.data(), mpi_count(first.size()), all_first.data(), counts);
  else
    all_first = first;
  const auto first_of = [&](int l0) {  // the points of the piece of group g that starts at l0
    std::size_t at = 0;
    for (int r = 0; r < P; ++r)
      for (const auto& p : sh.of[r])
        if (p.group == g) {
          if (p.l0 == l0) return &all_first[at];
          at += 3 * np;
        }
    return &all_first[0];
  };
  mine_v.clear();
  for (std::size_t i = 0; i < sh.of[me].size(); ++i) {
    const fiber_share::piece& p = sh.of[me][i];
    if (p.group != g) continue;
    for (int l = p.l0; l < p.l1; ++l) {
      fiber_points(mine[i], l - p.l0, a.data());
      const bool last = l + 1 == p.l1;
      if (!last) fiber_points(mine[i], l + 1 - p.l0, b.data());
      const double* next = last ? first_of(p.l1 == nf ? 0 : p.l1) : b.data();
      mine_v.resize(mine_v.size() + nv);
      fn(l, a.data(), next, l + 1 == nf ? shapes[g].wrap_shift : 0, &mine_v[mine_v.size() - nv],
         mine[i], l - p.l0);
    }
  }
  if (!w) return void(vals = mine_v);
  for (int r = 0; r < P; ++r) {
    counts[r] = 0;
    for (const auto& p : sh.of[r]) counts[r] += p.group == g ? (p.l1 - p.l0) * nv : 0;
  }
  vals.resize(me == 0 ? std::size_t(nf) * nv : 0);
  w->gather(mine_v.data(), mpi_count(mine_v.size()), vals.data(), counts);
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
