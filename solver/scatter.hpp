// The OpenMP colored scatter of spreading (42)/(48): no atomics, no locks, no grid copies.
#pragma once
#include <omp.h>

#include "kernels/spread.hpp"
#include "solver/markers.hpp"

namespace ff {

// Markers X (sorted by bucket, forces f) spread onto F: the buckets of one color in parallel
// (each whole on one thread, in marker order), color after color. A node gets its terms from at
// most one bucket per color, in marker order, colors in order: bitwise the same sum for any
// thread count. Call it from inside a parallel region: the team shares the buckets (outside
// one, a single thread spreads them all, in the same order).
template <class T>
void colored_spread(bool simd, kernel_kind kind, const point_view<T>& X, const T* const f[3],
                    const scatter_buckets& bk, const marker_sort& ms, T h, T scale,
                    const vec_view<T>& F) {
  for (const auto& color : bk.colors) {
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

}  // namespace ff
