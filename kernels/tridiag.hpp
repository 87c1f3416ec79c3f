// Periodic tridiagonal systems a_j x_{j-1} + b_j x_j + c_j x_{j+1} = d_j (j modulo n), the
// lines of the ADI sweeps (50) and of the Fourier-Toeplitz z-solves (53). The periodicity is
// removed as in (80)-(85): x_j = y_j + x_0 z_j on j = 1..n-1, then one scalar equation for x_0.
#pragma once

namespace ff::ref {

// Factor once per line (coefficients shared by all right-hand sides). work holds 3n values:
// [0, n) 1/pivot, [n, 2n) c_j/pivot, [2n, 3n) z_j with work[2n] = 1/(x_0 equation's pivot).
// singular: the system has the constants as null space (consistent data): x_0 := 0.
template <class T>
void periodic_tridiag_factor(int n, const T* a, const T* b, const T* c, T* work,
                             bool singular = false) {
  T* minv = work;
  T* cp = work + n;
  T* z = work + 2 * n;
  minv[1] = T(1) / b[1];
  cp[1] = c[1] * minv[1];
  for (int j = 2; j < n; ++j) {
    minv[j] = T(1) / (b[j] - a[j] * cp[j - 1]);
    cp[j] = c[j] * minv[j];
  }
  // z solves the interior system with x_0 = x_n = 1 moved to the right: -a_1, -c_{n-1}.
  for (int j = 1; j < n; ++j) z[j] = T(0);
  z[1] = -a[1];
  z[n - 1] += -c[n - 1];
  z[1] *= minv[1];
  for (int j = 2; j < n; ++j) z[j] = (z[j] - a[j] * z[j - 1]) * minv[j];
  for (int j = n - 2; j >= 1; --j) z[j] -= cp[j] * z[j + 1];
  z[0] = singular ? T(0) : T(1) / (b[0] + a[0] * z[n - 1] + c[0] * z[1]);
}

// Solves in place: d becomes x.
template <class T>
void periodic_tridiag_solve(int n, const T* a, const T* c, const T* work, T* d) {
  const T* minv = work;
  const T* cp = work + n;
  const T* z = work + 2 * n;
  d[1] *= minv[1];
  for (int j = 2; j < n; ++j) d[j] = (d[j] - a[j] * d[j - 1]) * minv[j];
  for (int j = n - 2; j >= 1; --j) d[j] -= cp[j] * d[j + 1];
  const T x0 = (d[0] - a[0] * d[n - 1] - c[0] * d[1]) * z[0];
  d[0] = x0;
  for (int j = 1; j < n; ++j) d[j] += x0 * z[j];
}

// The same system with x_0 found at the end of the forward recurrence, before any back
// substitution: y_1 and z_1 of x_j = y_j + x_0 z_j are sums of the forward values, y_1 =
// sum_m P_m g_m (g the forward-eliminated right side, P_1 = 1, P_{m+1} = -P_m cp_m). The
// streamed step needs this for its z-lines: every plane is then final on the way back. work
// holds 4n: [0, n) 1/pivot, [n, 2n) cp, [2n, 3n) z (back-substituted; z[0] = the inverse pivot
// of the x_0 equation, 0 if singular), [3n, 4n) P. n >= 3.
template <class T>
void periodic_tridiag_factor_x0first(int n, const T* a, const T* b, const T* c, T* work,
                                     bool singular = false) {
  T *minv = work, *cp = work + n, *z = work + 2 * n, *P = work + 3 * n;
  T sz = 0;
  for (int m = 1; m < n; ++m) {
    minv[m] = T(1) / (m == 1 ? b[1] : b[m] - a[m] * cp[m - 1]);
    cp[m] = c[m] * minv[m];
    z[m] = m == 1 ? (-a[1]) * minv[1] : ((m == n - 1 ? -c[m] : T(0)) - a[m] * z[m - 1]) * minv[m];
    P[m] = m == 1 ? T(1) : -(P[m - 1] * cp[m - 1]);
    sz = sz + P[m] * z[m];
  }
  z[0] = singular ? T(0) : T(1) / (b[0] + a[0] * z[n - 1] + c[0] * sz);
  for (int m = n - 2; m >= 1; --m) z[m] = z[m] - cp[m] * z[m + 1];
}

// Solves in place with the factor of periodic_tridiag_factor_x0first: d becomes x.
template <class T>
void periodic_tridiag_solve_x0first(int n, const T* a, const T* c, const T* work, T* d) {
  const T *minv = work, *cp = work + n, *z = work + 2 * n, *P = work + 3 * n;
  T sy = 0;
  for (int m = 1; m < n; ++m) {
    d[m] = m == 1 ? d[1] * minv[1] : (d[m] - a[m] * d[m - 1]) * minv[m];
    sy = sy + P[m] * d[m];
  }
  const T x0 = (d[0] - a[0] * d[n - 1] - c[0] * sy) * z[0];
  for (int m = n - 2; m >= 1; --m) d[m] -= cp[m] * d[m + 1];
  d[0] = x0;
  for (int m = 1; m < n; ++m) d[m] += x0 * z[m];
}

}  // namespace ff::ref

#include "kernels/simd.hpp"
#include "layout/grid.hpp"

namespace ff::simd {

// Many periodic tridiagonal systems at once, the paper's vector loop: the recurrence index m
// outermost, the lanes l (independent lines, contiguous in memory) innermost. Element m of lane
// l sits at [m * stride + l]; nl is a multiple of width<T>. cf(m, l) returns the coefficients
// (a, b, c) of lanes l .. l + width - 1 at m.
// The factor's forward recurrence (cp, z) and the forward elimination of the nd right-hand sides
// in one pass, the back substitution of z and of the d[s] in another, then x_0 and the periodic
// correction: element by element the arithmetic of ref::periodic_tridiag_factor and _solve (or,
// x0_first, of their _x0first forms), so the same results. Rows cp, z at [m * ws + l] (row 0
// unused). correct = false leaves x_0 in row 0 of each d[s] and the correction x_m += x_0 z_m
// (m >= 1) to the caller. x0_first: y_1 and z_1 are summed on the way forward, in acc (rows P, z_1,
// then y_1 of each d[s], at [r * ws + l]).
template <class T, class Coef>
void lanes_factor_solve(int n, int nl, const Coef& cf, T* cp, T* z, index_t ws, T* const* d, int nd,
                        index_t ds, bool correct = true, bool x0_first = false, T* acc = nullptr) {
  constexpr int W = width<T>;
  for (int m = 1; m < n; ++m)
    for (int l = 0; l < nl; l += W) {
      const auto [a, b, c] = cf(m, l);
      const index_t q = m * ws + l;
      const vec<T> mi = vec<T>(T(1)) / (m == 1 ? b : b - a * load_a(cp + q - ws));
      store_a(cp + q, c * mi);
      const vec<T> zm =
          m == 1 ? -a * mi : ((m == n - 1 ? -c : vec<T>(T(0))) - a * load_a(z + q - ws)) * mi;
      store_a(z + q, zm);
      vec<T> P;
      if (x0_first) {
        P = m == 1 ? vec<T>(T(1)) : -(load_a(acc + l) * load_a(cp + q - ws));
        store_a(acc + l, P);
        store_a(acc + ws + l, (m == 1 ? vec<T>(T(0)) : load_a(acc + ws + l)) + P * zm);
      }
      for (int s = 0; s < nd; ++s) {
        T* x = d[s] + m * ds + l;
        const vec<T> g = m == 1 ? load(x) * mi : (load(x) - a * load(x - ds)) * mi;
        store(x, g);
        if (x0_first) {
          T* sy = acc + (2 + s) * ws + l;
          store_a(sy, (m == 1 ? vec<T>(T(0)) : load_a(sy)) + P * g);
        }
      }
    }
  for (int m = n - 2; m >= 1; --m)
    for (int l = 0; l < nl; l += W) {
      const index_t q = m * ws + l;
      const vec<T> c = load_a(cp + q);
      store_a(z + q, load_a(z + q) - c * load_a(z + q + ws));
      for (int s = 0; s < nd; ++s) {
        T* x = d[s] + m * ds + l;
        store(x, load(x) - c * load(x + ds));
      }
    }
  for (int l = 0; l < nl; l += W) {
    const auto [a, b, c] = cf(0, l);
    const vec<T> z1 = x0_first ? load_a(acc + ws + l) : load_a(z + ws + l);
    const vec<T> zi = vec<T>(T(1)) / (b + a * load_a(z + (n - 1) * ws + l) + c * z1);
    for (int s = 0; s < nd; ++s) {
      T* q = d[s] + l;
      const vec<T> y1 = x0_first ? load_a(acc + (2 + s) * ws + l) : load(q + ds);
      const vec<T> x0 = (load(q) - a * load(q + (n - 1) * ds) - c * y1) * zi;
      store(q, x0);
      for (int m = 1; correct && m < n; ++m)
        store(q + m * ds, load(q + m * ds) + x0 * load_a(z + m * ws + l));
    }
  }
}

}  // namespace ff::simd
