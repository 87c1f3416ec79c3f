// An open fiber's bending force density (not the paper's; its leaflets' stiffness):
// f = -(kappa / ds^4) P X, P = D2^T D2, the gradient over dq ds of the energy per unit
// transverse length E = kappa / 2 sum_{m=1}^{np-2} |X_{m+1} - 2 X_m + X_{m-1}|^2 / ds^3,
// the discrete kappa / 2 int |X_ss|^2 ds with free ends (no moment, no shear force there).
#pragma once
#include <algorithm>

#include "kernels/fiber_force.hpp"

namespace ff {

// P_{k,k+j} of an open fiber of np points, |j| <= 2: sum over the second differences m that
// hold both k and k + j (m = 1..np-2) of w(k - m) w(k + j - m), w = (1, -2, 1). 0 for np < 3.
inline double bending_coef(int k, int j, int np) {
  const auto w = [](int d) { return d == 0 ? -2.0 : d == 1 || d == -1 ? 1.0 : 0.0; };
  double s = 0;
  for (int m = std::max({1, k - 1, k + j - 1}); m <= std::min({np - 2, k + 1, k + j + 1}); ++m)
    s += w(k - m) * w(k + j - m);
  return s;
}

// (P X)_k from the points X(i), i = k-2..k+2 within the fiber, in that order (T a lane batch
// of S or an S): the one sum of the force, the Newton residual and the Jacobian's products.
// P's rows sum to 0 (D2 of a constant is 0), so it sums P_kj (X_{k+j} - X_k): differences of
// size ds, not positions of size 1, whose round-off lam kappa / ds^4 would multiply.
template <class T, class S, class Point>
vec3<T> bending_row(int k, int np, Point&& X) {
  vec3<T> s{T(0), T(0), T(0)};
  const vec3<T> x = X(k);
  for (int j = std::max(-2, -k); j <= std::min(2, np - 1 - k); ++j)
    if (j != 0) s = s + T(S(bending_coef(k, j, np))) * (X(k + j) - x);
  return s;
}

// kappa / ds^4: the coefficient c of f = -c P X, in T.
template <class T>
T bending_scale(T kappa, T ds) {
  return kappa / (ds * ds * ds * ds);
}

}  // namespace ff

namespace ff::ref {

// Adds -c (P X)_k, c = kappa / ds^4, to f of fiber l (every real fiber when l < 0); X, f open
// fibers of np points. kappa >= 0; kappa = 0 adds nothing.
template <class T>
void bending_force(T kappa, T ds, const fiber_view<const T>& X, const fiber_view<T>& f,
                   int l = -1) {
  if (kappa == T(0)) return;
  const T c = bending_scale(kappa, ds);
  const int np = X.np, l0 = l < 0 ? 0 : l, l1 = l < 0 ? X.nf : l + 1;
  for (int fib = l0; fib < l1; ++fib)
    for (int k = 0; k < np; ++k) {
      const vec3<T> s = bending_row<T, T>(k, np, [&](int i) { return point_of(X, i, fib); });
      const index_t q = f.at(k, fib);
      f.x[q] -= c * s.x, f.y[q] -= c * s.y, f.z[q] -= c * s.z;
    }
}

// The stored energy E dq of fiber l (in double): kappa dq / 2 sum |D2 X|^2 / ds^3.
template <class T>
double bending_energy(double kappa, double ds, double dq, const fiber_view<const T>& X, int l) {
  double e = 0;
  for (int m = 1; m + 1 < X.np; ++m) {
    const auto d = [&](const T* v) {
      return double(v[X.at(m + 1, l)]) - 2 * double(v[X.at(m, l)]) + double(v[X.at(m - 1, l)]);
    };
    const double dx = d(X.x), dy = d(X.y), dz = d(X.z);
    e += dx * dx + dy * dy + dz * dz;
  }
  return kappa * dq / 2 * e / (ds * ds * ds);
}

}  // namespace ff::ref

namespace ff::simd {

// Same contract as ref::bending_force (the same operations in the same order: the same bits);
// lanes run over fibers, padding lanes included.
template <class T>
void bending_force(T kappa, T ds, const fiber_view<const T>& X, const fiber_view<T>& f,
                   int l = -1) {
  if (l >= 0) return ref::bending_force(kappa, ds, X, f, l);
  if (kappa == T(0)) return;
  const vec<T> c(bending_scale(kappa, ds));
  const int np = X.np;
  for (int l0 = 0; l0 < X.ld; l0 += width<T>)
    for (int k = 0; k < np; ++k) {
      const vec3<vec<T>> s =
          bending_row<vec<T>, T>(k, np, [&](int i) { return load_point(X, i, l0); });
      const index_t q = f.at(k, l0);
      store_a(f.x + q, load_a(f.x + q) - c * s.x);
      store_a(f.y + q, load_a(f.y + q) - c * s.y);
      store_a(f.z + q, load_a(f.z + q) - c * s.z);
    }
}

}  // namespace ff::simd
