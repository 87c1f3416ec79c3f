// The OpenMP colored scatter of spreading (42)/(48): no atomics on the lattice, no locks, no
// grid copies.
#pragma once
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <vector>

#include "kernels/spread.hpp"
#include "solver/step/markers.hpp"

namespace ff {

// Bucket b of the sorted markers X (forces f) spread onto F, in marker order.
template <class T>
void spread_bucket(bool simd, kernel_kind kind, const point_view<T>& X, const T* const f[3],
                   const marker_sort& ms, int b, T h, T scale, const vec_view<T>& F) {
  const int m0 = ms.begin[b], count = ms.begin[b + 1] - m0;
  if (count == 0) return;
  const point_view<T> Xb{X.x + m0, X.y + m0, X.z + m0, count};
  const T* fb[3] = {f[0] + m0, f[1] + m0, f[2] + m0};
  if (simd)
    simd::spread(kind, Xb, fb, h, scale, F);
  else
    ref::spread(kind, Xb, fb, h, scale, F);
}

// The two ends of a color's bucket list, shared by a team of two: thread 0 takes buckets from
// the front, thread 1 from the back, until they meet (one atomic word: front << 32 | back).
struct bucket_ends {
  std::atomic<std::uint64_t> v{0};
  void reset(std::size_t n) { v.store(n); }
  int take(int side) {  // the next index from this side, -1 once the two ends have met
    std::uint64_t e = v.load(), next;
    int i;
    do {
      const std::uint32_t front = std::uint32_t(e >> 32), back = std::uint32_t(e);
      if (front >= back) return -1;
      i = int(side == 0 ? front : back - 1);
      next = side == 0 ? e + (std::uint64_t(1) << 32) : e - 1;
    } while (!v.compare_exchange_weak(e, next));
    return i;
  }
};

// Markers X (sorted by bucket, forces f) spread onto F: the buckets of one color in parallel
// (each whole on one thread, in marker order), color after color. A node gets its terms from at
// most one bucket per color, in marker order, colors in order: bitwise the same sum for any
// thread count and any order of a color's buckets. Call it from inside a parallel region: the
// team shares the buckets (outside one, a single thread spreads them all, in the same order).
// colors: the buckets of each color, in the order the threads take them. A team of two with
// `ends` takes them from both ends of each list (bk.colors: thread 0 the low slabs, whose
// markers its shares of the other phases hold, thread 1 the high ones): 12% less time at 64^3
// than a dynamic schedule of the lists largest first (0.83 against 0.95 ms, five alternating
// runs), which stays for other teams (largest_first).
template <class T>
void colored_spread(bool simd, kernel_kind kind, const point_view<T>& X, const T* const f[3],
                    const std::vector<std::vector<int>>& colors, const marker_sort& ms, T h,
                    T scale, const vec_view<T>& F, bucket_ends* ends = nullptr) {
  const bool two_ended = ends && omp_get_num_threads() == 2;
  for (const auto& color : colors) {
    if (two_ended) {
#pragma omp single
      ends->reset(color.size());
      for (int i; (i = ends->take(omp_get_thread_num())) >= 0;)
        spread_bucket(simd, kind, X, f, ms, color[i], h, scale, F);
#pragma omp barrier
      continue;
    }
#pragma omp for schedule(dynamic, 1)
    for (size_t i = 0; i < color.size(); ++i)
      spread_bucket(simd, kind, X, f, ms, color[i], h, scale, F);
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
