// Shared helpers of the kernel tests: random data, a dense reference solver, closed-form laws.
// Everything here is independent of the kernels under test (only their data types are used).
#pragma once
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <type_traits>
#include <utility>
#include <vector>

#include "kernels/mat3.hpp"
#include "kernels/tension.hpp"
#include "layout/fibers.hpp"
#include "layout/grid.hpp"

namespace ff::test {

using rng = std::mt19937_64;
using ld = long double;

inline double uniform(rng& g, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(g);
}

// The round-off tolerances of the brief: 1e-12 relative in double, 1e-5 in float.
template <class T>
constexpr double rel_tol() {
  return std::is_same<T, float>::value ? 1e-5 : 1e-12;
}

template <class T>
constexpr double eps() {
  return std::numeric_limits<T>::epsilon();
}

inline int pmod(int i, int n) { return ((i % n) + n) % n; }

template <class V>
double max_abs(const V& v) {
  double m = 0;
  for (const auto& x : v) m = std::max(m, double(std::abs(x)));
  return m;
}

template <class V, class W>
double max_diff(const V& a, const W& b) {
  double m = 0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, double(std::abs(ld(a[i]) - ld(b[i]))));
  return m;
}

// ---- Dense linear algebra in long double: the independent reference for the solvers. ----

struct dense {
  int n = 0;
  std::vector<ld> a;  // row-major n x n
  explicit dense(int nn) : n(nn), a(std::size_t(nn) * nn, 0) {}
  ld& operator()(int i, int j) { return a[std::size_t(i) * n + j]; }
  ld operator()(int i, int j) const { return a[std::size_t(i) * n + j]; }
};

// Gaussian elimination with partial pivoting.
inline std::vector<ld> dense_solve(dense m, std::vector<ld> b) {
  const int n = m.n;
  for (int col = 0; col < n; ++col) {
    int piv = col;
    for (int r = col + 1; r < n; ++r)
      if (std::abs(m(r, col)) > std::abs(m(piv, col))) piv = r;
    for (int j = 0; j < n; ++j) std::swap(m(col, j), m(piv, j));
    std::swap(b[col], b[piv]);
    for (int r = col + 1; r < n; ++r) {
      const ld l = m(r, col) / m(col, col);
      for (int j = col; j < n; ++j) m(r, j) -= l * m(col, j);
      b[r] -= l * b[col];
    }
  }
  for (int r = n - 1; r >= 0; --r) {
    for (int j = r + 1; j < n; ++j) b[r] -= m(r, j) * b[j];
    b[r] /= m(r, r);
  }
  return b;
}

inline std::vector<ld> dense_matvec(const dense& m, const std::vector<ld>& x) {
  std::vector<ld> y(m.n, 0);
  for (int i = 0; i < m.n; ++i)
    for (int j = 0; j < m.n; ++j) y[i] += m(i, j) * x[j];
  return y;
}

// ---- Lattice fields. ----

template <class T>
void fill_random(vec_field<T>& u, rng& g) {
  const int n = u.g.n;
  for (int s = 0; s < 3; ++s)
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) u[s][u.g.at(i, j, k)] = T(uniform(g, -1, 1));
}

template <class T>
void fill_random(scalar_field<T>& p, rng& g) {
  const int n = p.g.n;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) p.v[p.g.at(i, j, k)] = T(uniform(g, -1, 1));
}

// ---- Closed-form stress-strain laws (the definitions of kernels/tension.hpp's comment). ----

inline ld sigma_of(const tension_law<double>& law, ld t) {
  switch (law.kind) {
    case law_kind::linear:
      return law.k * t;
    case law_kind::quadratic:
      return law.k * t * t;
    default:
      return t > law.t0 ? law.k * (t - law.t0) * (t - law.t0) : 0;
  }
}

inline ld dsigma_of(const tension_law<double>& law, ld t) {
  switch (law.kind) {
    case law_kind::linear:
      return law.k;
    case law_kind::quadratic:
      return 2 * law.k * t;
    default:
      return t > law.t0 ? 2 * law.k * (t - law.t0) : 0;
  }
}

inline std::vector<tension_law<double>> all_laws(double k = 2.0) {
  return {{law_kind::linear, k, 0}, {law_kind::quadratic, k, 0}, {law_kind::slack, k, 0.9}};
}

// ---- Fibers (one closed fiber in a block of one real lane). ----

inline void set_point(fiber_block<double>& b, int k, vec3<double> p, int l = 0) {
  const index_t q = index_t(k) * b.ld + l;
  b.x[q] = p.x, b.y[q] = p.y, b.z[q] = p.z;
}

inline vec3<double> get_point(const fiber_block<double>& b, int k, int l = 0) {
  const index_t q = index_t(k) * b.ld + l;
  return {b.x[q], b.y[q], b.z[q]};
}

// Circle of radius a about c in the plane z = c.z, point k at angle 2 pi k / np.
inline vec3<double> circle_point(vec3<double> c, double a, int k, int np) {
  const double th = 2 * M_PI * k / np;
  return c + a * vec3<double>{std::cos(th), std::sin(th), 0};
}

// A random smooth-ish closed curve about (0.5, 0.5, 0.5): a tilted circle of radius 0.1, two
// random Fourier modes of amplitude 0.02 and point noise 0.002.
inline fiber_block<double> random_closed_fiber(int np, rng& g) {
  fiber_block<double> b(1, np);
  vec3<double> m[4];
  for (auto& v : m) v = {uniform(g, -0.02, 0.02), uniform(g, -0.02, 0.02), uniform(g, -0.02, 0.02)};
  const double tilt = uniform(g, 0.2, 0.8);
  for (int k = 0; k < np; ++k) {
    const double th = 2 * M_PI * k / np;
    const vec3<double> ring{std::cos(th), std::sin(th) * std::cos(tilt),
                            std::sin(th) * std::sin(tilt)};
    const vec3<double> noise{uniform(g, -2e-3, 2e-3), uniform(g, -2e-3, 2e-3),
                             uniform(g, -2e-3, 2e-3)};
    set_point(b, k,
              vec3<double>{0.5, 0.5, 0.5} + 0.1 * ring + std::cos(2 * th) * m[0] +
                  std::sin(2 * th) * m[1] + std::cos(3 * th) * m[2] + std::sin(3 * th) * m[3] +
                  noise);
  }
  b.fill_padding();
  return b;
}

// Mean link length |X_{k+1} - X_k| of fiber 0.
inline double mean_link(const fiber_block<double>& b) {
  double s = 0;
  for (int k = 0; k < b.np; ++k) s += norm(get_point(b, (k + 1) % b.np) - get_point(b, k));
  return s / b.np;
}

// Relative round-off of the force on a regular polygon of np points, |X| <= xmax, link length L.
// Round-off: the points carry errors ~eps |X|, a relative error eps |X|/L of each link, amplified
// by (1 + t sigma'/sigma) in |g| and by 1/(2 sin(pi/np)) in the cancellation of g+ and g-.
inline double polygon_tolerance(const tension_law<double>& law, double t, double L, double xmax,
                                int np) {
  const double sig = double(sigma_of(law, t));
  if (sig == 0) return 0;  // slack links: exactly no force
  const double amp = (1 + t * double(dsigma_of(law, t)) / sig) / (2 * std::sin(M_PI / np));
  return 8 * eps<double>() * (xmax / L) * amp;
}

}  // namespace ff::test
