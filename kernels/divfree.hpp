// The divergence-free interaction (after Bao, Donev, Griffith, McQueen & Peskin, J. Comput. Phys.
// 2017, on our collocated lattice): a fiber point moves with the curl of the interpolated vector
// potential, U(X) = curl_X sum_x delta_h(X - x) A(x) h^3 = sum_x grad delta_h(X - x) x A(x) h^3,
// whose divergence is zero at every X, not only on the lattice; spreading is its adjoint,
// g(x) = sum_k f_k x grad delta_h(X_k - x) (power identity (43): sum_k f.U = sum_x g.A h^3).
// Both use the cubic B-spline (delta.hpp), not (40): a velocity that is a derivative of the
// interpolant is second-order accurate only for a kernel with constant second moment (the
// cosine kernel's first moment varies with the point's offset, an O(1) error in the curl).
#pragma once
#include "kernels/delta.hpp"
#include "layout/fibers.hpp"

namespace ff::ref {

// phi'(r) of the cubic B-spline: -2r + (3/2) r |r| for |r| < 1, -sign(r) (2 - |r|)^2 / 2 to 2.
template <class T>
T dphi_bspline3(T r) {
  const T a = std::abs(r);
  if (a < T(1)) return -T(2) * r + T(1.5) * r * a;
  if (a < T(2)) return (r < 0 ? T(0.5) : T(-0.5)) * (T(2) - a) * (T(2) - a);
  return T(0);
}

// The point's stencil (delta.hpp) and, per axis, the derivatives d[j] = phi'(s - (i0 + j)).
template <class T>
struct dstencil {
  stencil<T> st;
  T dx[4], dy[4], dz[4];
};

template <class T>
void point_dstencil(T x, T y, T z, T h, int n, dstencil<T>& d) {
  point_stencil(kernel_kind::bspline3, x, y, z, h, n, d.st);
  const T s[3] = {x / h, y / h, z / h};
  T* out[3] = {d.dx, d.dy, d.dz};
  for (int a = 0; a < 3; ++a) {
    const T f = s[a] - std::floor(s[a]);
    for (int j = 0; j < 4; ++j) out[a][j] = dphi_bspline3(f + T(1) - T(j));
  }
}

// fn(G, q) for the box's nodes q in planes [k0, k1), rows [j0, j1): G = h grad_X of phi phi phi.
template <class T, class F>
void for_dbox(const dstencil<T>& d, const grid_shape& g, int k0, int k1, int j0, int j1, F&& fn) {
  const stencil<T>& st = d.st;
  for (int c = 0; c < 4; ++c) {
    if (st.k[c] < k0 || st.k[c] >= k1) continue;
    for (int b = 0; b < 4; ++b) {
      if (st.j[b] < j0 || st.j[b] >= j1) continue;
      for (int a = 0; a < 4; ++a) {
        const T G[3] = {d.dx[a] * st.wy[b] * st.wz[c], st.wx[a] * d.dy[b] * st.wz[c],
                        st.wx[a] * st.wy[b] * d.dz[c]};
        fn(G, g.at(st.i[a], st.j[b], st.k[c]));
      }
    }
  }
}

// Adds into U[s][p] the part of U = sum grad delta_h(X - x) x A(x) h^3 from planes [k0, k1).
template <class T>
void curl_interp(const vec_view<const T>& A, T h, const point_view<T>& X, T* const U[3], int k0 = 0,
                 int k1 = -1) {
  const grid_shape& g = A.g;
  if (k1 < 0) k1 = g.n;
  dstencil<T> d;
  for (int p = 0; p < X.count; ++p) {
    point_dstencil(X.x[p], X.y[p], X.z[p], h, g.n, d);
    T acc[3] = {0, 0, 0};
    for_dbox(d, g, k0, k1, 0, g.n, [&](const T G[3], index_t q) {  // G x A
      acc[0] += G[1] * A.c[2][q] - G[2] * A.c[1][q];
      acc[1] += G[2] * A.c[0][q] - G[0] * A.c[2][q];
      acc[2] += G[0] * A.c[1][q] - G[1] * A.c[0][q];
    });
    for (int s = 0; s < 3; ++s) U[s][p] += acc[s] / h;
  }
}

// F += scale sum_k f_k x grad delta_h(X_k - x) on planes [k0, k1), rows [j0, j1) (f carries dq ds).
template <class T>
void curl_spread(const point_view<T>& X, const T* const f[3], T h, T scale, const vec_view<T>& F,
                 int k0 = 0, int k1 = -1, int j0 = 0, int j1 = -1) {
  const grid_shape& g = F.g;
  if (k1 < 0) k1 = g.n;
  if (j1 < 0) j1 = g.n;
  const T c0 = scale / (h * h * h * h);  // grad delta_h = grad(phi phi phi) / h^4
  dstencil<T> d;
  for (int p = 0; p < X.count; ++p) {
    point_dstencil(X.x[p], X.y[p], X.z[p], h, g.n, d);
    const T fp[3] = {c0 * f[0][p], c0 * f[1][p], c0 * f[2][p]};
    for_dbox(d, g, k0, k1, j0, j1, [&](const T G[3], index_t q) {  // f x G
      F.c[0][q] += fp[1] * G[2] - fp[2] * G[1];
      F.c[1][q] += fp[2] * G[0] - fp[0] * G[2];
      F.c[2][q] += fp[0] * G[1] - fp[1] * G[0];
    });
  }
}

}  // namespace ff::ref

namespace ff::simd {

// The derivative weights of a batch (delta_batch's points): per axis d[a][p] = phi'(s_p - (i0_p
// + a)) = -(1-f)^2/2, (3f^2 - 4f)/2, -(3g^2 - 4g)/2, f^2/2 with f the offset, g = 1 - f.
template <class T>
struct ddelta_batch {
  alignas(64) T dx[4][batch_size], dy[4][batch_size], dz[4][batch_size];
  alignas(64) T dq[batch_size][4];  // point p's x-derivatives contiguous
};

template <class T>
void derivative_coefficients(const point_view<T>& X, int first, T h, ddelta_batch<T>& dd) {
  const int count = std::min(batch_size, X.count - first);
  alignas(64) T s[3][batch_size];
  for (int p = 0; p < batch_size; ++p) {
    const int q = first + std::min(p, count - 1);
    s[0][p] = X.x[q] / h, s[1][p] = X.y[q] / h, s[2][p] = X.z[q] / h;
  }
  T(*out[3])[batch_size] = {dd.dx, dd.dy, dd.dz};
  const vec<T> half(T(0.5)), three(T(3)), four(T(4)), one(T(1));
  for (int a = 0; a < 3; ++a)
    for (int p = 0; p < batch_size; p += width<T>) {
      const vec<T> v = load_a(s[a] + p), f = v - xsimd::floor(v), g = one - f;
      store_a(out[a][0] + p, -half * g * g), store_a(out[a][3] + p, half * f * f);
      store_a(out[a][1] + p, half * (three * f - four) * f);
      store_a(out[a][2] + p, -half * (three * g - four) * g);
    }
  transpose_4xn(dd.dx[0], dd.dx[1], dd.dx[2], dd.dx[3], dd.dq[0], batch_size);
}

// fn(d, dd, first, p) for each point of X, its batch's weights and derivatives made once per 64
// points; a point whose box wraps in x goes to scalar(m) instead (the scalar path).
template <class T, class F, class S>
void for_points(const point_view<T>& X, T h, const grid_shape& g, F&& fn, S&& scalar) {
  delta_batch<T> d;
  ddelta_batch<T> dd;
  for (int first = 0; first < X.count; first += batch_size) {
    delta_coefficients(kernel_kind::bspline3, X, first, h, g, d);
    derivative_coefficients(X, first, h, dd);
    for (int p = 0; p < d.count; ++p) d.i0[p] + 3 >= g.n ? scalar(first + p) : fn(d, dd, first, p);
  }
}

// Same contract as ref::curl_interp. Per point, separable: per plane the rows summed with
// broadcast y-weights and y-derivatives along the x-run of 4, then times w_z or phi'_z; the
// x-weights and x-derivatives as 4-vectors at the end. A box that wraps in x: the scalar path.
template <class T>
void curl_interp(const vec_view<const T>& A, T h, const point_view<T>& X, T* const U[3], int k0 = 0,
                 int k1 = -1) {
  const grid_shape& g = A.g;
  if (k1 < 0) k1 = g.n;
  using Q = quad<T>;
  auto scalar = [&](int m) {
    T* const Um[3] = {U[0] + m, U[1] + m, U[2] + m};
    ref::curl_interp(A, h, point_view<T>{X.x + m, X.y + m, X.z + m, 1}, Um, k0, k1);
  };
  auto simd = [&](const delta_batch<T>& d, const ddelta_batch<T>& dd, int first, int p) {
    Q t01(T(0)), t02(T(0)), t10(T(0)), t12(T(0)), t20(T(0)), t21(T(0));
    for (int c = 0; c < 4; ++c) {
      if (d.plane[c][p] < k0 || d.plane[c][p] >= k1) continue;
      Q s0(T(0)), s1(T(0)), s2(T(0)), d0(T(0)), d2(T(0));
      for (int b = 0; b < 4; ++b) {
        const index_t q = d.row(b, c, p);
        const Q a0 = qload(A.c[0] + q), a1 = qload(A.c[1] + q), a2 = qload(A.c[2] + q);
        const Q wy(d.wy[b][p]), dy(dd.dy[b][p]);
        s0 = fmadd(wy, a0, s0), s1 = fmadd(wy, a1, s1), s2 = fmadd(wy, a2, s2);
        d0 = fmadd(dy, a0, d0), d2 = fmadd(dy, a2, d2);
      }
      const Q wz(d.wz[c][p]), dz(dd.dz[c][p]);
      t01 = fmadd(wz, s1, t01), t02 = fmadd(wz, s2, t02);  // G_x = phi'_x phi_y phi_z
      t10 = fmadd(wz, d0, t10), t12 = fmadd(wz, d2, t12);  // G_y = phi_x phi'_y phi_z
      t20 = fmadd(dz, s0, t20), t21 = fmadd(dz, s1, t21);  // G_z = phi_x phi_y phi'_z
    }
    const Q wx = qload_a(d.wq[p]), dx = qload_a(dd.dq[p]);
    T acc[3];
    hadd3(wx * (t12 - t21), wx * t20 - dx * t02, dx * t01 - wx * t10, acc);  // G x A
    for (int s = 0; s < 3; ++s) U[s][first + p] += acc[s] / h;
  };
  for_points(X, h, g, simd, scalar);
}

// Same contract as ref::curl_spread: per point and row (b, c), f x G along the x-run of 4 as
// the x-weights and x-derivatives times scalars. Points one after another (collisions summed).
template <class T>
void curl_spread(const point_view<T>& X, const T* const f[3], T h, T scale, const vec_view<T>& F,
                 int k0 = 0, int k1 = -1, int j0 = 0, int j1 = -1) {
  const grid_shape& g = F.g;
  if (k1 < 0) k1 = g.n;
  if (j1 < 0) j1 = g.n;
  const T c0 = scale / (h * h * h * h);
  using Q = quad<T>;
  auto scalar = [&](int m) {
    const T* const fm[3] = {f[0] + m, f[1] + m, f[2] + m};
    ref::curl_spread(point_view<T>{X.x + m, X.y + m, X.z + m, 1}, fm, h, scale, F, k0, k1, j0, j1);
  };
  auto simd = [&](const delta_batch<T>& d, const ddelta_batch<T>& dd, int first, int p) {
    const int m = first + p;
    const T fx = c0 * f[0][m], fy = c0 * f[1][m], fz = c0 * f[2][m];
    const Q wx = qload_a(d.wq[p]), dx = qload_a(dd.dq[p]);
    for (int c = 0; c < 4; ++c) {
      if (d.plane[c][p] < k0 || d.plane[c][p] >= k1) continue;
      const T wz = d.wz[c][p], dz = dd.dz[c][p];
      for (int b = 0; b < 4; ++b) {
        if (d.yrow[b][p] < j0 || d.yrow[b][p] >= j1) continue;
        const T ww = d.wy[b][p] * wz, wd = d.wy[b][p] * dz, dw = dd.dy[b][p] * wz;
        const index_t q = d.row(b, c, p);
        T *F0 = F.c[0] + q, *F1 = F.c[1] + q, *F2 = F.c[2] + q;
        fmadd(wx, Q(fy * wd - fz * dw), qload(F0)).store_unaligned(F0);
        (qload(F1) + (dx * Q(fz * ww) - wx * Q(fx * wd))).store_unaligned(F1);
        (qload(F2) + (wx * Q(fx * dw) - dx * Q(fy * ww))).store_unaligned(F2);
      }
    }
  };
  for_points(X, h, g, simd, scalar);
}

}  // namespace ff::simd
