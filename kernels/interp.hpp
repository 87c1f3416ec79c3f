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

namespace ff::simd {

// Same contract as ref::interp. Per point, separable (FINUFFT's way): per plane c the rows
// summed with broadcast y-weights along the contiguous x-run of 4, then times w_z; the x-weights
// as one 4-wide vector at the end. A box that wraps in x takes the scalar path.
template <class T>
void interp(kernel_kind kind, const vec_view<const T>& u, T h, const point_view<T>& X,
            T* const U[3], int k0 = 0, int k1 = -1) {
  const grid_shape& g = u.g;
  if (k1 < 0) k1 = g.n;
  delta_batch<T> d;
  const bool whole = k0 <= 0 && k1 >= g.n;  // every plane: no per-plane test
  for (int first = 0; first < X.count; first += batch_size) {
    delta_coefficients(kind, X, first, h, g, d);
    for (int p = 0; p < d.count; ++p) {
      T acc[3] = {0, 0, 0};
      if (d.i0[p] + 3 < g.n) {
        const T *u0 = u.c[0], *u1 = u.c[1], *u2 = u.c[2];
        const quad<T> wy[4] = {quad<T>(d.wy[0][p]), quad<T>(d.wy[1][p]), quad<T>(d.wy[2][p]),
                               quad<T>(d.wy[3][p])};
        const index_t yo[4] = {d.yoff[0][p], d.yoff[1][p], d.yoff[2][p], d.yoff[3][p]};
        quad<T> a0(T(0)), a1(T(0)), a2(T(0));
        for (int c = 0; c < 4; ++c) {
          if (!whole && (d.plane[c][p] < k0 || d.plane[c][p] >= k1)) continue;
          const index_t zo = d.zoff[c][p];
          quad<T> c0(T(0)), c1(T(0)), c2(T(0));  // per plane: FMA chains of 4
          for (int b = 0; b < 4; ++b) {          // sum_b wy u(row b, c)
            const index_t q = zo + yo[b];
            c0 = fmadd(wy[b], qload(u0 + q), c0);
            c1 = fmadd(wy[b], qload(u1 + q), c1);
            c2 = fmadd(wy[b], qload(u2 + q), c2);
          }
          const quad<T> wz(d.wz[c][p]);
          a0 = fmadd(wz, c0, a0), a1 = fmadd(wz, c1, a1), a2 = fmadd(wz, c2, a2);
        }
        const quad<T> wq = qload_a(d.wq[p]);  // the x-weights, applied once
        a0 *= wq, a1 *= wq, a2 *= wq;
        hadd3(a0, a1, a2, acc);
      } else {
        for_rows_of(d, p, k0, k1, [&](int, int, T w, index_t q) {
          const index_t row = q - d.i0[p];
          for (int a = 0; a < 4; ++a) {
            const index_t qa = row + wrap(d.i0[p] + a, g.n);
            for (int s = 0; s < 3; ++s) acc[s] += w * d.wq[p][a] * u.c[s][qa];
          }
        });
      }
      for (int s = 0; s < 3; ++s) U[s][first + p] += acc[s];
    }
  }
}

// The paper's form, kept for the benchmark: the 64 coefficients DELTA(M, NPT) and node indices
// INDEX(M, NPT) of a batch, then for each M a vector GATHER over the points of the batch.
template <class T>
void interp_gather(kernel_kind kind, const vec_view<const T>& u, T h, const point_view<T>& X,
                   T* const U[3]) {
  using idx = typename ivec<T>::value_type;
  constexpr int W = width<T>;
  const grid_shape& g = u.g;
  delta_batch<T> d;
  alignas(64) T delta[64][batch_size];
  alignas(64) idx index[64][batch_size];
  for (int first = 0; first < X.count; first += batch_size) {
    delta_coefficients(kind, X, first, h, g, d);
    for (int c = 0; c < 4; ++c)
      for (int b = 0; b < 4; ++b)
        for (int a = 0; a < 4; ++a) {
          const int M = 16 * c + 4 * b + a;
          for (int p = 0; p < batch_size; ++p) {  // the paper's DO 10 loop, NPT innermost
            delta[M][p] = d.wx[a][p] * d.wy[b][p] * d.wz[c][p];
            index[M][p] = idx(d.row(b, c, p) - d.i0[p] + wrap(d.i0[p] + a, g.n));
          }
        }
    for (int p = 0; p < batch_size; p += W) {
      vec<T> acc[3] = {vec<T>(T(0)), vec<T>(T(0)), vec<T>(T(0))};
      for (int M = 0; M < 64; ++M) {
        const ivec<T> ix = xsimd::load_aligned(index[M] + p);
        const vec<T> w = load_a(delta[M] + p);
        for (int s = 0; s < 3; ++s) acc[s] = fmadd(w, vec<T>::gather(u.c[s], ix), acc[s]);
      }
      alignas(64) T out[W];
      for (int s = 0; s < 3; ++s) {
        store_a(out, acc[s]);
        for (int l = 0; l < W && p + l < d.count; ++l) U[s][first + p + l] += out[l];
      }
    }
  }
}

}  // namespace ff::simd
