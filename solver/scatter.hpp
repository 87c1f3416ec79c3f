// The OpenMP colored scatter of spreading (42)/(48): no atomics, no locks, no grid copies.
#pragma once
#include <omp.h>

#include <algorithm>
#include <vector>

#include "kernels/spread.hpp"
#include "solver/markers.hpp"

namespace ff {

// Markers X (sorted by bucket, forces f) spread onto F: the buckets of one color in parallel
// (each whole on one thread, in marker order), color after color. A node gets its terms from at
// most one bucket per color, in marker order, colors in order: bitwise the same sum for any
// thread count. Call it from inside a parallel region: the team shares the buckets (outside
// one, a single thread spreads them all, in the same order).
// colors: the buckets of each color, in the order the threads take them (bk.colors, or those
// lists largest first, which balances the dynamic schedule better).
template <class T>
void colored_spread(bool simd, kernel_kind kind, const point_view<T>& X, const T* const f[3],
                    const std::vector<std::vector<int>>& colors, const marker_sort& ms, T h,
                    T scale, const vec_view<T>& F) {
  for (const auto& color : colors) {
#pragma omp for schedule(dynamic, 1)
    for (size_t i = 0; i < color.size(); ++i) {
      const int m0 = ms.begin[color[i]], count = ms.begin[color[i] + 1] - m0;
      if (count == 0) continue;
      const point_view<T> Xb{X.x + m0, X.y + m0, X.z + m0, count};
      const T* fb[3] = {f[0] + m0, f[1] + m0, f[2] + m0};
      if (simd)
        simd::spread(kind, Xb, fb, h, scale, F);
      else
        ref::spread(kind, Xb, fb, h, scale, F);
    }
  }
}

// The buckets of each color, largest first (ties by index): the order colored_spread's threads
// take them in. Any order gives the same sums; this one balances the threads.
inline void largest_first(const scatter_buckets& bk, const marker_sort& ms,
                          std::vector<std::vector<int>>& colors) {
  colors = bk.colors;
  for (auto& c : colors)
    std::sort(c.begin(), c.end(), [&](int a, int b) {
      const int na = ms.begin[a + 1] - ms.begin[a], nb = ms.begin[b + 1] - ms.begin[b];
      return na != nb ? na > nb : a < b;
    });
}

}  // namespace ff
