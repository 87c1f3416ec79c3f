// Regularized delta functions (39)-(40) and the 4x4x4 stencil of a fiber point.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>

#include "kernels/simd.hpp"
#include "layout/fibers.hpp"
#include "layout/grid.hpp"

namespace ff {

enum class kernel_kind { cosine, peskin4, bspline3 };
// The fluid-fiber interaction: the paper's (41)-(42), or the divergence-free pair (divfree.hpp).
enum class interaction_kind { paper, divfree };

namespace ref {

// (40): phi(r) = (1 + cos(pi r / 2)) / 4 for |r| < 2, delta_h(x) = phi(x / h) / h.
template <class T>
T phi_cosine(T r) {
  const T a = std::abs(r);
  return a < T(2) ? (T(1) + std::cos(T(M_PI) * a / T(2))) / T(4) : T(0);
}

// Peskin's standard 4-point kernel (Acta Numerica 2002): also has zero first moment.
template <class T>
T phi_peskin4(T r) {
  const T a = std::abs(r);
  if (a < T(1)) return (T(3) - T(2) * a + std::sqrt(T(1) + T(4) * a - T(4) * a * a)) / T(8);
  if (a < T(2)) return (T(5) - T(2) * a - std::sqrt(T(-7) + T(12) * a - T(4) * a * a)) / T(8);
  return T(0);
}

// The cubic B-spline (C^2; reproduces linear functions, constant second moment): the kernel of
// the divergence-free interaction, whose velocity is a derivative of the interpolant.
template <class T>
T phi_bspline3(T r) {
  const T a = std::abs(r);
  if (a < T(1)) return T(2) / T(3) - a * a + a * a * a / T(2);
  if (a < T(2)) return (T(2) - a) * (T(2) - a) * (T(2) - a) / T(6);
  return T(0);
}

template <class T>
T phi(kernel_kind kind, T r) {
  return kind == kernel_kind::cosine    ? phi_cosine(r)
         : kind == kernel_kind::peskin4 ? phi_peskin4(r)
                                        : phi_bspline3(r);
}

// One axis of the stencil: s = X/h in lattice units; nodes i0 .. i0+3 (unwrapped) get the
// weights w[j] = phi(s - (i0 + j)). Returns i0 = floor(s) - 1.
template <class T>
int axis_weights(kernel_kind kind, T s, T w[4]) {
  const T fl = std::floor(s);
  const T f = s - fl;
  for (int j = 0; j < 4; ++j) w[j] = phi(kind, f + T(1) - T(j));
  return static_cast<int>(fl) - 1;
}

// The 4x4x4 box of a point: wrapped node indices per axis and the 1D weights (39).
template <class T>
struct stencil {
  int i[4], j[4], k[4];
  T wx[4], wy[4], wz[4];
};

template <class T>
void point_stencil(kernel_kind kind, T x, T y, T z, T h, int n, stencil<T>& st) {
  const int i0 = axis_weights(kind, x / h, st.wx);
  const int j0 = axis_weights(kind, y / h, st.wy);
  const int k0 = axis_weights(kind, z / h, st.wz);
  for (int a = 0; a < 4; ++a) {
    st.i[a] = wrap(i0 + a, n);
    st.j[a] = wrap(j0 + a, n);
    st.k[a] = wrap(k0 + a, n);
  }
}

// Calls fn(w, q) for the 64 nodes q of the box with weight w = phi phi phi (39), skipping the
// nodes outside lattice planes k0 <= k < k1 and rows j0 <= j < j1.
template <class T, class F>
void for_box(const stencil<T>& st, const grid_shape& g, int k0, int k1, F&& fn, int j0 = 0,
             int j1 = 1 << 30) {
  for (int c = 0; c < 4; ++c) {
    if (st.k[c] < k0 || st.k[c] >= k1) continue;
    for (int b = 0; b < 4; ++b) {
      if (st.j[b] < j0 || st.j[b] >= j1) continue;
      for (int a = 0; a < 4; ++a)
        fn(st.wx[a] * st.wy[b] * st.wz[c], g.at(st.i[a], st.j[b], st.k[c]));
    }
  }
}

// Plane index K of a point: it lies on or above plane K and below plane K+1.
template <class T>
int plane_index(T z, T h, int n) {
  const int k = static_cast<int>(std::floor(z / h));
  return unsigned(k) < unsigned(n) ? k : wrap(k, n);  // the division only outside the box
}

}  // namespace ref
}  // namespace ff

namespace ff::simd {

// The 1D weights and wrapped base nodes of a batch of 64 points (the paper's DELTA(M, NPT) in
// separable form): per axis wx[a][p] = phi(s_p - (i0_p + a)); wq[p] holds point p's x-weights
// contiguous, for the 4-wide x-run.
template <class T>
struct delta_batch {
  using idx = typename ivec<T>::value_type;
  alignas(64) T wx[4][batch_size], wy[4][batch_size], wz[4][batch_size];
  alignas(64) T wq[batch_size][4];
  alignas(64) int i0[batch_size];  // wrapped base node along x
  // Row (b, c) of point p, nodes (i0 + a, j0 + b, k0 + c) wrapped in y and z, starts at node
  // zoff[c][p] + yoff[b][p] (row()); plane[c][p] = k0 + c and yrow[b][p] = j0 + b wrapped.
  alignas(64) idx yoff[4][batch_size], zoff[4][batch_size], plane[4][batch_size];
  alignas(64) idx yrow[4][batch_size];
  int count;
  index_t row(int b, int c, int p) const { return index_t(zoff[c][p] + yoff[b][p]); }
};

// Taylor coefficients (-1)^k / (2k + odd)!, k < N.
template <int N>
constexpr std::array<double, N> taylor_coefficients(int odd) {
  std::array<double, N> c{};
  double f = 1;
  for (int m = 2; m <= odd; ++m) f *= m;
  for (int k = 0; k < N; ++k) {
    c[k] = (k % 2 ? -1 : 1) / f;
    f *= double(2 * k + 1 + odd) * double(2 * k + 2 + odd);
  }
  return c;
}

// sin and cos of (pi/2) f for f in [0, 1], without range reduction: Taylor series in
// t = (pi/2) min(f, 1 - f) <= pi/4 (to t^17 and t^18 in double, t^9 and t^10 in float: the
// truncation is below half an ulp), sin and cos swapped for f > 1/2 (1 - f is exact there).
template <class T>
std::pair<vec<T>, vec<T>> sincos_quarter(const vec<T>& f) {
  using V = vec<T>;
  constexpr int ns = sizeof(T) == 8 ? 9 : 5;
  static constexpr std::array<double, ns> cs = taylor_coefficients<ns>(1);
  static constexpr std::array<double, ns + 1> cc = taylor_coefficients<ns + 1>(0);
  const auto hi = f > V(T(0.5));
  const V t = V(T(M_PI / 2)) * xsimd::select(hi, V(T(1)) - f, f), t2 = t * t;
  V ps = V(T(cs[ns - 1])), pc = V(T(cc[ns]));
  for (int k = ns - 2; k >= 0; --k) ps = fmadd(ps, t2, V(T(cs[k])));
  for (int k = ns - 1; k >= 0; --k) pc = fmadd(pc, t2, V(T(cc[k])));
  const V sn = ps * t;
  return {xsimd::select(hi, pc, sn), xsimd::select(hi, sn, pc)};
}

// Weights of one axis for W points at once: one sin/cos pair (cosine) or one sqrt (Peskin) per
// point instead of four kernel evaluations. Stores the wrapped base node as T.
template <class T>
void axis_weights(kernel_kind kind, const vec<T>& s, T n, T (*w)[batch_size], T* base, int p) {
  const vec<T> fl = xsimd::floor(s), f = s - fl;
  vec<T> w0, w1, w2, w3;
  if (kind == kernel_kind::cosine) {  // (40) at f+1, f, f-1, f-2: (1 -+ sin, 1 +- cos) / 4
    const auto sc = sincos_quarter(f);
    const vec<T> q(T(0.25));
    w0 = q - q * sc.first, w1 = q + q * sc.second, w2 = q + q * sc.first, w3 = q - q * sc.second;
  } else if (kind == kernel_kind::bspline3) {  // (1-f)^3, 3f^3-6f^2+4, 3g^3-6g^2+4, f^3 (/6)
    const vec<T> o(T(1)), g = o - f, s(T(1) / T(6)), f2 = f * f, g2 = g * g;
    w0 = s * (g2 * g), w3 = s * (f2 * f);
    w1 = s * (T(3) * f2 * f - T(6) * f2 + T(4)), w2 = s * (T(3) * g2 * g - T(6) * g2 + T(4));
  } else {
    const vec<T> r = xsimd::sqrt(vec<T>(T(1)) + vec<T>(T(4)) * f * (vec<T>(T(1)) - f));
    const vec<T> e(T(0.125)), a = (vec<T>(T(3)) - f - f) * e, b = (vec<T>(T(1)) + f + f) * e;
    w0 = a - r * e, w1 = a + r * e, w2 = b + r * e, w3 = b - r * e;
  }
  store_a(w[0] + p, w0), store_a(w[1] + p, w1), store_a(w[2] + p, w2), store_a(w[3] + p, w3);
  const vec<T> b0 = fl - vec<T>(T(1));
  store_a(base + p, b0 - vec<T>(n) * xsimd::floor(b0 / vec<T>(n)));  // wrapped to [0, n)
}

// Points first .. first + min(64, X.count - first) - 1; lanes past the end get the last point.
template <class T>
void delta_coefficients(kernel_kind kind, const point_view<T>& X, int first, T h,
                        const grid_shape& g, delta_batch<T>& d) {
  const int n = g.n;
  constexpr int W = width<T>;
  d.count = std::min(batch_size, X.count - first);
  alignas(64) T px[batch_size], py[batch_size], pz[batch_size], bx[batch_size], by[batch_size],
      bz[batch_size];
  if (d.count == batch_size) {  // a full batch: whole vectors
    const vec<T> hv(h);
    for (int p = 0; p < batch_size; p += W) {
      store_a(px + p, load(X.x + first + p) / hv), store_a(py + p, load(X.y + first + p) / hv);
      store_a(pz + p, load(X.z + first + p) / hv);
    }
  } else {
    for (int p = 0; p < batch_size; ++p) {
      const int q = first + std::min(p, d.count - 1);
      px[p] = X.x[q] / h, py[p] = X.y[q] / h, pz[p] = X.z[q] / h;
    }
  }
  for (int p = 0; p < batch_size; p += W) {
    axis_weights(kind, load_a(px + p), T(n), d.wx, bx, p);
    axis_weights(kind, load_a(py + p), T(n), d.wy, by, p);
    axis_weights(kind, load_a(pz + p), T(n), d.wz, bz, p);
  }
  using I = ivec<T>;
  using ii = typename I::value_type;
  const I nI = I(ii(n)), sy = I(ii(g.sy)), sz = I(ii(g.sz)), wy = I(ii(n * g.sy)),
          pm = I(ii(g.pmask)), kb = I(ii(g.kb));
  for (int p = 0; p < batch_size; p += W) {  // the rows' offsets, wrapped in y and z
    const I bi = xsimd::batch_cast<ii>(load_a(bx + p)), bj = xsimd::batch_cast<ii>(load_a(by + p));
    const I bk = xsimd::batch_cast<ii>(load_a(bz + p));
    const I yo0 = bj * sy;         // the rest adds and wraps
    for (int a = 0; a < 4; ++a) {  // y-row b = a and plane c = a
      const I jj = bj + I(ii(a)), kk = bk + I(ii(a));
      const I yo = yo0 + I(ii(a)) * sy, kw = xsimd::select(kk >= nI, kk - nI, kk);
      xsimd::select(jj >= nI, yo - wy, yo).store_aligned(d.yoff[a] + p);
      xsimd::select(jj >= nI, jj - nI, jj).store_aligned(d.yrow[a] + p);
      const I ks = kw - kb, kslot = xsimd::select(ks < I(ii(0)), ks + nI, ks) & pm;
      (bi + kslot * sz).store_aligned(d.zoff[a] + p);  // the plane's slot (grid_shape)
      kw.store_aligned(d.plane[a] + p);
    }
  }
  for (int p = 0; p < batch_size; ++p) d.i0[p] = int(bx[p]);
  transpose_4xn(d.wx[0], d.wx[1], d.wx[2], d.wx[3], d.wq[0], batch_size);
}

// fn(b, c, w_bc, q): the 16 rows (b, c) of point p's box inside planes [k0, k1) and rows
// [j0, j1): q is the node of the row's first x (unwrapped along x), w_bc = wy[b] wz[c].
template <class T, class F>
void for_rows_of(const delta_batch<T>& d, int p, int k0, int k1, F&& fn, int j0 = 0,
                 int j1 = 1 << 30) {
  for (int c = 0; c < 4; ++c) {
    if (d.plane[c][p] < k0 || d.plane[c][p] >= k1) continue;
    for (int b = 0; b < 4; ++b)
      if (d.yrow[b][p] >= j0 && d.yrow[b][p] < j1)
        fn(b, c, d.wy[b][p] * d.wz[c][p], d.row(b, c, p));
  }
}

}  // namespace ff::simd
