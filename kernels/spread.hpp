// Spreading (42)/(48): F(x) += sum_k f_k delta_h(x - X_k) dq ds, the SCATTER of the paper.
#pragma once
#include "kernels/delta.hpp"
#include "layout/fibers.hpp"

namespace ff::ref {

// f[s][p] already carries the quadrature weight dq ds; `scale` multiplies the result (dt/rho in
// (49), 1 for a plain F). Only lattice planes k0 <= k < k1 are written.
template <class T>
void spread(kernel_kind kind, const point_view<T>& X, const T* const f[3], T h, T scale,
            const vec_view<T>& F, int k0 = 0, int k1 = -1) {
  const grid_shape& g = F.g;
  if (k1 < 0) k1 = g.n;
  const T c0 = scale / (h * h * h);  // delta_h = phi phi phi / h^3
  stencil<T> st;
  for (int p = 0; p < X.count; ++p) {
    point_stencil(kind, X.x[p], X.y[p], X.z[p], h, g.n, st);
    const T fp[3] = {c0 * f[0][p], c0 * f[1][p], c0 * f[2][p]};
    for_box(st, g, k0, k1, [&](T w, index_t q) {
      for (int s = 0; s < 3; ++s) F.c[s][q] += w * fp[s];
    });
  }
}

}  // namespace ff::ref
