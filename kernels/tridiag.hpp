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

}  // namespace ff::ref

#include "kernels/simd.hpp"
#include "layout/grid.hpp"

namespace ff::simd {

// Many periodic tridiagonal systems at once, the paper's vector loop: the recurrence index m
// outermost, the lanes l (independent lines, contiguous in memory) innermost. Element m of lane
// l sits at [m * stride + l]; nl is a multiple of width<T>. cf(m, l) returns the coefficients
// (a, b, c) of lanes l .. l + width - 1 at m. Factor rows: minv, cp, z at [m * ws + l];
// z row 0 holds the inverse pivot of the x_0 equation (set it to 0 for a singular lane).
template <class T, class Coef>
void lanes_factor(int n, int nl, const Coef& cf, T* minv, T* cp, T* z, index_t ws) {
  constexpr int W = width<T>;
  for (int l = 0; l < nl; l += W) {
    const auto [a, b, c] = cf(1, l);
    const vec<T> mi = vec<T>(T(1)) / b;
    store_a(minv + ws + l, mi), store_a(cp + ws + l, c * mi), store_a(z + ws + l, -a * mi);
  }
  for (int m = 2; m < n; ++m)
    for (int l = 0; l < nl; l += W) {
      const auto [a, b, c] = cf(m, l);
      const index_t q = m * ws + l, p = q - ws;
      const vec<T> mi = vec<T>(T(1)) / (b - a * load_a(cp + p));
      const vec<T> zin = m == n - 1 ? -c : vec<T>(T(0));
      store_a(minv + q, mi), store_a(cp + q, c * mi);
      store_a(z + q, (zin - a * load_a(z + p)) * mi);
    }
  for (int m = n - 2; m >= 1; --m)
    for (int l = 0; l < nl; l += W) {
      const index_t q = m * ws + l;
      store_a(z + q, load_a(z + q) - load_a(cp + q) * load_a(z + q + ws));
    }
  for (int l = 0; l < nl; l += W) {
    const auto [a, b, c] = cf(0, l);
    const vec<T> den = b + a * load_a(z + (n - 1) * ws + l) + c * load_a(z + ws + l);
    store_a(z + l, vec<T>(T(1)) / den);
  }
}

// Solves nd right-hand sides d[s] (element m of lane l at d[s][m * ds + l]) in place.
template <class T, class Coef>
void lanes_solve(int n, int nl, const Coef& cf, const T* minv, const T* cp, const T* z, index_t ws,
                 T* const* d, int nd, index_t ds) {
  constexpr int W = width<T>;
  for (int l = 0; l < nl; l += W)
    for (int s = 0; s < nd; ++s) store(d[s] + ds + l, load(d[s] + ds + l) * load_a(minv + ws + l));
  for (int m = 2; m < n; ++m)
    for (int l = 0; l < nl; l += W) {
      const vec<T> a = std::get<0>(cf(m, l)), mi = load_a(minv + m * ws + l);
      for (int s = 0; s < nd; ++s) {
        T* q = d[s] + m * ds + l;
        store(q, (load(q) - a * load(q - ds)) * mi);
      }
    }
  for (int m = n - 2; m >= 1; --m)
    for (int l = 0; l < nl; l += W) {
      const vec<T> c = load_a(cp + m * ws + l);
      for (int s = 0; s < nd; ++s) {
        T* q = d[s] + m * ds + l;
        store(q, load(q) - c * load(q + ds));
      }
    }
  for (int l = 0; l < nl; l += W) {
    const auto [a, b, c] = cf(0, l);
    (void)b;
    const vec<T> zi = load_a(z + l);
    for (int s = 0; s < nd; ++s) {
      T* q = d[s] + l;
      const vec<T> x0 = (load(q) - a * load(q + (n - 1) * ds) - c * load(q + ds)) * zi;
      store(q, x0);
      for (int m = 1; m < n; ++m) store(q + m * ds, load(q + m * ds) + x0 * load_a(z + m * ws + l));
    }
  }
}

// lanes_factor and lanes_solve fused, for systems solved once: the forward recurrence of the
// factor (cp, z) and the forward elimination of the nd right-hand sides in one pass, the back
// substitution of z and of the d[s] in another, then x_0 and the periodic correction. Element by
// element the same arithmetic as the two calls, so the same results, with no inverse-pivot row
// and fewer passes over the coefficients and the data. Rows as in lanes_factor. correct =
// false leaves x_0 in row 0 of each d[s] and the correction x_m += x_0 z_m (m >= 1) to the
// caller (z row 0 is not written).
template <class T, class Coef>
void lanes_factor_solve(int n, int nl, const Coef& cf, T* cp, T* z, index_t ws, T* const* d, int nd,
                        index_t ds, bool correct = true) {
  constexpr int W = width<T>;
  for (int m = 1; m < n; ++m)
    for (int l = 0; l < nl; l += W) {
      const auto [a, b, c] = cf(m, l);
      const index_t q = m * ws + l;
      const vec<T> mi = vec<T>(T(1)) / (m == 1 ? b : b - a * load_a(cp + q - ws));
      store_a(cp + q, c * mi);
      if (m == 1)
        store_a(z + q, -a * mi);
      else
        store_a(z + q, ((m == n - 1 ? -c : vec<T>(T(0))) - a * load_a(z + q - ws)) * mi);
      for (int s = 0; s < nd; ++s) {
        T* x = d[s] + m * ds + l;
        store(x, m == 1 ? load(x) * mi : (load(x) - a * load(x - ds)) * mi);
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
    const vec<T> zi =
        vec<T>(T(1)) / (b + a * load_a(z + (n - 1) * ws + l) + c * load_a(z + ws + l));
    for (int s = 0; s < nd; ++s) {
      T* q = d[s] + l;
      const vec<T> x0 = (load(q) - a * load(q + (n - 1) * ds) - c * load(q + ds)) * zi;
      store(q, x0);
      for (int m = 1; correct && m < n; ++m)
        store(q + m * ds, load(q + m * ds) + x0 * load_a(z + m * ws + l));
    }
  }
}

}  // namespace ff::simd
