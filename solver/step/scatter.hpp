// Spreading (42)/(48) by plane owners: no atomics on the lattice, no locks, no grid copies, and
// one summation order for every decomposition of the planes (OpenMP threads, a streamed pass,
// the lattice's parts). Node (i, j, P) sums the terms of the markers of plane index K = P-2, P-1,
// P, P+1 in that order, each index's markers in list order (by row, then as sorted). A marker near
// an owner's boundary is spread by every owner its box reaches, each writing only its own planes.
#pragma once
#include <omp.h>

#include <algorithm>
#include <vector>

#include "kernels/divfree.hpp"
#include "kernels/spread.hpp"
#include "solver/step/markers.hpp"

namespace ff {

// The markers of plane index K mod n (K unwrapped, -2 <= K <= n + 1) spread into planes
// lo <= k < hi (unwrapped, inside [0, n)) and rows j0 <= j < j1: the marker rows J that reach
// them, J = j0 - 2 .. j1 wrapped, in list (ascending J) order. curl: the divergence-free
// interaction's spreading (kernels/divfree.hpp) instead of (48).
template <class T>
void spread_index(bool simd, kernel_kind kind, const point_view<T>& X, const T* const f[3],
                  const marker_sort& ms, int K, int lo, int hi, int j0, int j1, T h, T scale,
                  const vec_view<T>& F, bool curl = false) {
  const int n = ms.n, k = wrap(K, n);
  if (lo >= hi) return;
  auto run = [&](int m0, int m1) {
    if (m1 <= m0) return;
    const point_view<T> Xb{X.x + m0, X.y + m0, X.z + m0, m1 - m0};
    const T* fb[3] = {f[0] + m0, f[1] + m0, f[2] + m0};
    if (curl && simd)
      simd::curl_spread(Xb, fb, h, scale, F, lo, hi, j0, j1);
    else if (curl)
      ref::curl_spread(Xb, fb, h, scale, F, lo, hi, j0, j1);
    else if (simd)
      simd::spread(kind, Xb, fb, h, scale, F, lo, hi, j0, j1);
    else
      ref::spread(kind, Xb, fb, h, scale, F, lo, hi, j0, j1);
  };
  auto rows = [&](int J0, int J1) { run(ms.rows_begin(k, J0), ms.rows_begin(k, J1)); };
  const int a = j0 - 2, b = j1 + 1;  // marker rows a <= J < b, cyclic
  if (b - a >= n)
    run(ms.plane_begin(k), ms.plane_end(k));
  else if (a < 0)
    rows(0, b), rows(a + n, n);
  else if (b > n)
    rows(0, b - n), rows(a, n);
  else
    rows(a, b);
}

// An owner's planes p0 <= P < p1 (rows j0 <= j < j1) from every marker that reaches them.
template <class T>
void spread_planes(bool simd, kernel_kind kind, const point_view<T>& X, const T* const f[3],
                   const marker_sort& ms, int p0, int p1, int j0, int j1, T h, T scale,
                   const vec_view<T>& F, bool curl = false) {
  for (int K = p0 - 2; K <= p1; ++K)
    spread_index(simd, kind, X, f, ms, K, std::max(K - 1, p0), std::min(K + 3, p1), j0, j1, h,
                 scale, F, curl);
}

// Owners' planes [lo, hi) (all n by default; a part's planes) for `team` threads: owner t
// gets [bounds[t], bounds[t + 1]), cut where the running count of the markers that reach the
// planes passes t / team of its total.
inline void plane_owners(const marker_sort& ms, int team, std::vector<int>& bounds, int lo = 0,
                         int hi = -1) {
  const int n = ms.n;
  if (hi < 0) hi = n;
  auto count = [&](int K) { return ms.plane_end(wrap(K, n)) - ms.plane_begin(wrap(K, n)); };
  std::vector<long> cum(hi - lo + 1, 0);
  for (int P = lo; P < hi; ++P)
    cum[P - lo + 1] = cum[P - lo] + count(P - 2) + count(P - 1) + count(P) + count(P + 1);
  const long total = cum[hi - lo];
  bounds.assign(team + 1, hi);
  bounds[0] = lo;
  for (int t = 1; t < team; ++t) {
    const long goal = total * t / team;
    int P = bounds[t - 1];
    while (P < hi && cum[P - lo] < goal) ++P;
    bounds[t] = total > 0 ? P : lo + int(share(hi - lo, t, team).first);
  }
}

}  // namespace ff
