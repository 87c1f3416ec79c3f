// The z-lines of the ADI sweep (50) one plane at a time, for a streamed pass: the forward step of
// plane m from plane m-1's, x_0 after the last plane, the back substitution of plane m from plane
// m+1's. Element by element the arithmetic of simd::lanes_factor_solve with x0_first (and of
// ref::periodic_tridiag_*_x0first): the same results as the z-sweep of a whole lattice. The lanes
// are the nodes (i, j) of a plane with i0 <= i < i1 (a thread's columns; i0, i1 multiples of the
// vector width, i1 <= the row stride) and j0 <= j < j1; every pointer is a plane's first node.
#pragma once
#include "kernels/adi.hpp"

namespace ff {

// The planes of one z-sweep step: d the three components (in: the right side; out: the
// eliminated g, or the solution x), cz the factor rows (cp, z), acc the forward sums (P, z_1,
// y_1 of each component).
template <class T>
struct zplanes {
  T* d[3];
  T *cp, *z;
};
template <class T>
struct zsums {
  T* acc[5];  // P, z_1, y_1 of u, v, w: one plane each
};
// The nodes of a plane a kernel call takes: rows j0 <= j < j1, columns i0 <= i < i1.
struct zlanes {
  int j0, j1, i0, i1;
};

namespace ref {

// Plane m (1 <= m < n) forward: prev is plane m-1 (unused for m = 1), conv u_z^n of plane m.
template <class T>
void zsweep_forward(const adi_coeffs<T>& cf, int m, int n, const grid_shape& g, const T* conv,
                    const zplanes<T>& cur, const zplanes<T>& prev, const zsums<T>& s,
                    const zlanes& r) {
  const T b = T(1) + T(2) * cf.nu;
  for (int j = r.j0; j < r.j1; ++j)
    for (int i = r.i0; i < r.i1; ++i) {
      const index_t q = i + g.sy * j;
      const T w = conv[q], a = -cf.nu - cf.gamma * w, c = -cf.nu + cf.gamma * w;
      const T mi = T(1) / (m == 1 ? b : b - a * prev.cp[q]);
      cur.cp[q] = c * mi;
      const T zm = m == 1 ? (-a) * mi : ((m == n - 1 ? -c : T(0)) - a * prev.z[q]) * mi;
      cur.z[q] = zm;
      const T P = m == 1 ? T(1) : -(s.acc[0][q] * prev.cp[q]);
      s.acc[0][q] = P;
      s.acc[1][q] = (m == 1 ? T(0) : s.acc[1][q]) + P * zm;
      for (int c3 = 0; c3 < 3; ++c3) {
        const T gm = m == 1 ? cur.d[c3][q] * mi : (cur.d[c3][q] - a * prev.d[c3][q]) * mi;
        cur.d[c3][q] = gm;
        s.acc[2 + c3][q] = (m == 1 ? T(0) : s.acc[2 + c3][q]) + P * gm;
      }
    }
}

// x_0 into d0 (plane 0's right side in, its solution out), from conv0 = u_z^n of plane 0 and the
// last plane's forward values.
template <class T>
void zsweep_x0(const adi_coeffs<T>& cf, int /*n*/, const grid_shape& g, const T* conv0,
               T* const d0[3], const zplanes<T>& last, const zsums<T>& s, const zlanes& r) {
  const T b = T(1) + T(2) * cf.nu;
  for (int j = r.j0; j < r.j1; ++j)
    for (int i = r.i0; i < r.i1; ++i) {
      const index_t q = i + g.sy * j;
      const T w = conv0[q], a = -cf.nu - cf.gamma * w, c = -cf.nu + cf.gamma * w;
      const T zi = T(1) / (b + a * last.z[q] + c * s.acc[1][q]);
      for (int c3 = 0; c3 < 3; ++c3)
        d0[c3][q] = (d0[c3][q] - a * last.d[c3][q] - c * s.acc[2 + c3][q]) * zi;
    }
}

// Plane m (n-1 >= m >= 1) back: y_m = g_m - cp_m y_{m+1} (y: the planes of y_{m+1} in, of y_m
// out), z_m likewise in cur.z (next.z holds z_{m+1}), and the solution x_m = y_m + x_0 z_m into
// cur.d. x0: plane 0's solution.
template <class T>
void zsweep_back(int m, int n, const grid_shape& g, const zplanes<T>& cur, const T* next_z,
                 T* const y[3], T* const x0[3], const zlanes& r) {
  for (int j = r.j0; j < r.j1; ++j)
    for (int i = r.i0; i < r.i1; ++i) {
      const index_t q = i + g.sy * j;
      const T cp = cur.cp[q];
      const T zm = m == n - 1 ? cur.z[q] : cur.z[q] - cp * next_z[q];
      cur.z[q] = zm;
      for (int c3 = 0; c3 < 3; ++c3) {
        const T ym = m == n - 1 ? cur.d[c3][q] : cur.d[c3][q] - cp * y[c3][q];
        y[c3][q] = ym;
        cur.d[c3][q] = ym + x0[c3][q] * zm;
      }
    }
}

}  // namespace ref

namespace simd {

// Same contracts as the ref:: kernels, i along the vector lanes.
template <class T>
void zsweep_forward(const adi_coeffs<T>& cf, int m, int n, const grid_shape& g, const T* conv,
                    const zplanes<T>& cur, const zplanes<T>& prev, const zsums<T>& s,
                    const zlanes& r) {
  constexpr int W = width<T>;
  const vec<T> nu(cf.nu), gamma(cf.gamma), b(T(1) + T(2) * cf.nu), one(T(1)), zero(T(0));
  for (int j = r.j0; j < r.j1; ++j)
    for (int i = r.i0; i < r.i1; i += W) {
      const index_t q = i + g.sy * j;
      const vec<T> w = load_a(conv + q), a = -nu - gamma * w, c = -nu + gamma * w;
      const vec<T> mi = one / (m == 1 ? b : b - a * load_a(prev.cp + q));
      store_a(cur.cp + q, c * mi);
      const vec<T> zm = m == 1 ? -a * mi : ((m == n - 1 ? -c : zero) - a * load_a(prev.z + q)) * mi;
      store_a(cur.z + q, zm);
      const vec<T> P = m == 1 ? one : -(load_a(s.acc[0] + q) * load_a(prev.cp + q));
      store_a(s.acc[0] + q, P);
      store_a(s.acc[1] + q, (m == 1 ? zero : load_a(s.acc[1] + q)) + P * zm);
      for (int c3 = 0; c3 < 3; ++c3) {
        T* x = cur.d[c3] + q;
        const vec<T> gm = m == 1 ? load_a(x) * mi : (load_a(x) - a * load_a(prev.d[c3] + q)) * mi;
        store_a(x, gm);
        T* sy = s.acc[2 + c3] + q;
        store_a(sy, (m == 1 ? zero : load_a(sy)) + P * gm);
      }
    }
}

template <class T>
void zsweep_x0(const adi_coeffs<T>& cf, int /*n*/, const grid_shape& g, const T* conv0,
               T* const d0[3], const zplanes<T>& last, const zsums<T>& s, const zlanes& r) {
  constexpr int W = width<T>;
  const vec<T> nu(cf.nu), gamma(cf.gamma), b(T(1) + T(2) * cf.nu);
  for (int j = r.j0; j < r.j1; ++j)
    for (int i = r.i0; i < r.i1; i += W) {
      const index_t q = i + g.sy * j;
      const vec<T> w = load_a(conv0 + q), a = -nu - gamma * w, c = -nu + gamma * w;
      const vec<T> zi = vec<T>(T(1)) / (b + a * load_a(last.z + q) + c * load_a(s.acc[1] + q));
      for (int c3 = 0; c3 < 3; ++c3)
        store_a(
            d0[c3] + q,
            (load_a(d0[c3] + q) - a * load_a(last.d[c3] + q) - c * load_a(s.acc[2 + c3] + q)) * zi);
    }
}

template <class T>
void zsweep_back(int m, int n, const grid_shape& g, const zplanes<T>& cur, const T* next_z,
                 T* const y[3], T* const x0[3], const zlanes& r) {
  constexpr int W = width<T>;
  for (int j = r.j0; j < r.j1; ++j)
    for (int i = r.i0; i < r.i1; i += W) {
      const index_t q = i + g.sy * j;
      const vec<T> cp = load_a(cur.cp + q);
      const vec<T> zm =
          m == n - 1 ? load_a(cur.z + q) : load_a(cur.z + q) - cp * load_a(next_z + q);
      store_a(cur.z + q, zm);
      for (int c3 = 0; c3 < 3; ++c3) {
        const vec<T> gm = load_a(cur.d[c3] + q);
        const vec<T> ym = m == n - 1 ? gm : gm - cp * load_a(y[c3] + q);
        store_a(y[c3] + q, ym);
        store_a(cur.d[c3] + q, ym + load_a(x0[c3] + q) * zm);
      }
    }
}

}  // namespace simd
}  // namespace ff
