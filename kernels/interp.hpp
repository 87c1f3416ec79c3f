// Interpolation (41)/(45)/(54): U(X) = sum_x u(x) delta_h(x - X) h^3, the GATHER of the paper.
#pragma once
#include "kernels/delta.hpp"
#include "layout/fibers.hpp"

namespace ff::ref {

// Adds into U[s][p] the contributions of lattice planes k0 <= k < k1 (the whole lattice by
// default: a z-slab or a streamed plane window sums its part). U must be zeroed by the caller.
template <class T>
void interp(kernel_kind kind, const vec_view<const T>& u, T h, const point_view<T>& X,
            T* const U[3], int k0 = 0, int k1 = -1) {
  const grid_shape& g = u.g;
  if (k1 < 0) k1 = g.n;
  stencil<T> st;
  for (int p = 0; p < X.count; ++p) {
    point_stencil(kind, X.x[p], X.y[p], X.z[p], h, g.n, st);
    T acc[3] = {0, 0, 0};
    for_box(st, g, k0, k1, [&](T w, index_t q) {  // delta_h(x - X) h^3 = w
      for (int s = 0; s < 3; ++s) acc[s] += w * u.c[s][q];
    });
    for (int s = 0; s < 3; ++s) U[s][p] += acc[s];
  }
}

}  // namespace ff::ref
