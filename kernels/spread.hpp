// Spreading (42)/(48): F(x) += sum_k f_k delta_h(x - X_k) dq ds, the SCATTER of the paper.
#pragma once
#include "kernels/delta.hpp"
#include "layout/fibers.hpp"

namespace ff::ref {

// f[s][p] already carries the quadrature weight dq ds; `scale` multiplies the result (dt/rho in
// (49), 1 for a plain F). Only lattice planes k0 <= k < k1 and rows j0 <= j < j1 are written
// (a plane owner's share, or a thread's rows of a streamed plane).
template <class T>
void spread(kernel_kind kind, const point_view<T>& X, const T* const f[3], T h, T scale,
            const vec_view<T>& F, int k0 = 0, int k1 = -1, int j0 = 0, int j1 = -1) {
  const grid_shape& g = F.g;
  if (k1 < 0) k1 = g.n;
  if (j1 < 0) j1 = g.n;
  const T c0 = scale / (h * h * h);  // delta_h = phi phi phi / h^3
  stencil<T> st;
  for (int p = 0; p < X.count; ++p) {
    point_stencil(kind, X.x[p], X.y[p], X.z[p], h, g.n, st);
    const T fp[3] = {c0 * f[0][p], c0 * f[1][p], c0 * f[2][p]};
    for_box(
        st, g, k0, k1,
        [&](T w, index_t q) {
          for (int s = 0; s < 3; ++s) F.c[s][q] += w * fp[s];
        },
        j0, j1);
  }
}

}  // namespace ff::ref

namespace ff::simd {

// Same contract as ref::spread. Per point, separable: per plane c the force times the x-weights
// and w_z as a 4-vector g, then F += w_y g along the contiguous x-run of each of the plane's 4
// rows. Points are added one after another, so points sharing nodes (a scatter collision) are
// summed correctly.
template <class T>
void spread(kernel_kind kind, const point_view<T>& X, const T* const f[3], T h, T scale,
            const vec_view<T>& F, int k0 = 0, int k1 = -1, int j0 = 0, int j1 = -1) {
  const grid_shape& g = F.g;
  if (k1 < 0) k1 = g.n;
  if (j1 < 0) j1 = g.n;
  const T c0 = scale / (h * h * h);
  const bool all_rows = j0 <= 0 && j1 >= g.n;
  const bool whole = k0 <= 0 && k1 >= g.n && all_rows;  // every node: no per-row test
  delta_batch<T> d;
  for (int first = 0; first < X.count; first += batch_size) {
    delta_coefficients(kind, X, first, h, g, d);
    for (int p = 0; p < d.count; ++p) {
      const T fp[3] = {c0 * f[0][first + p], c0 * f[1][first + p], c0 * f[2][first + p]};
      if (d.i0[p] + 3 < g.n) {
        const quad<T> wq = qload_a(d.wq[p]);
        const quad<T> f0 = wq * quad<T>(fp[0]), f1 = wq * quad<T>(fp[1]), f2 = wq * quad<T>(fp[2]);
        const index_t yo[4] = {d.yoff[0][p], d.yoff[1][p], d.yoff[2][p], d.yoff[3][p]};
        T *F0 = F.c[0], *F1 = F.c[1], *F2 = F.c[2];
        for (int c = 0; c < 4; ++c) {
          if (!whole && (d.plane[c][p] < k0 || d.plane[c][p] >= k1)) continue;
          const quad<T> wz(d.wz[c][p]), g0 = wz * f0, g1 = wz * f1, g2 = wz * f2;
          const index_t zo = d.zoff[c][p];
          for (int b = 0; b < 4; ++b) {  // F(row b, c) += wy (wz wx f)
            if (!all_rows && (d.yrow[b][p] < j0 || d.yrow[b][p] >= j1)) continue;
            const index_t q = zo + yo[b];
            const quad<T> w(d.wy[b][p]);
            fmadd(w, g0, qload(F0 + q)).store_unaligned(F0 + q);
            fmadd(w, g1, qload(F1 + q)).store_unaligned(F1 + q);
            fmadd(w, g2, qload(F2 + q)).store_unaligned(F2 + q);
          }
        }
      } else {
        for_rows_of(
            d, p, k0, k1,
            [&](int, int, T w, index_t q) {
              const index_t row = q - d.i0[p];
              for (int a = 0; a < 4; ++a) {
                const index_t qa = row + wrap(d.i0[p] + a, g.n);
                for (int s = 0; s < 3; ++s) F.c[s][qa] += w * d.wq[p][a] * fp[s];
              }
            },
            j0, j1);
      }
    }
  }
}

// The paper's form, kept for the benchmark: DELTA(M, NPT) times the force, vectorized over the
// points of a batch, then a SCATTER that adds point by point (no fetch-and-add in hardware).
template <class T>
void spread_scatter(kernel_kind kind, const point_view<T>& X, const T* const f[3], T h, T scale,
                    const vec_view<T>& F) {
  const grid_shape& g = F.g;
  const T c0 = scale / (h * h * h);
  delta_batch<T> d;
  alignas(64) T contrib[3][batch_size];
  for (int first = 0; first < X.count; first += batch_size) {
    delta_coefficients(kind, X, first, h, g, d);
    for (int c = 0; c < 4; ++c)
      for (int b = 0; b < 4; ++b)
        for (int a = 0; a < 4; ++a) {
          for (int p = 0; p < d.count; ++p) {
            const T w = c0 * d.wx[a][p] * d.wy[b][p] * d.wz[c][p];
            for (int s = 0; s < 3; ++s) contrib[s][p] = w * f[s][first + p];
          }
          for (int p = 0; p < d.count; ++p) {
            const index_t q = d.row(b, c, p) - d.i0[p] + wrap(d.i0[p] + a, g.n);
            for (int s = 0; s < 3; ++s) F.c[s][q] += contrib[s][p];
          }
        }
  }
}

}  // namespace ff::simd
