// The divergence-free interaction (kernels/divfree.hpp, kernels/curl.hpp) against independent
// truths: the power identity to round-off; the interpolant against the curl, by finite
// differences, of an interpolated potential summed here in long double; its divergence by
// finite differences at random points (falls as eps^2: zero, where the paper's stays O(1));
// constants; SIMD against ref; the whole pair (spectral potential, then the curl of its
// interpolant) on a divergence-free field: second order.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "kernels/divfree.hpp"
#include "kernels/interp.hpp"
#include "kernels/spread.hpp"
#include "kernels/vector_potential.hpp"
#include "test_util.hpp"

namespace {

using ff::test::ld;

template <class T>
struct pts {
  std::vector<T> x, y, z, f[3];
  ff::point_view<T> view() const { return {x.data(), y.data(), z.data(), int(x.size())}; }
  T* const* fp() { return fptr; }
  T* fptr[3];
};

template <class T>
pts<T> random_points(int count, ff::test::rng& r) {
  pts<T> P;
  for (int i = 0; i < count; ++i) {
    P.x.push_back(T(ff::test::uniform(r, 0, 1))), P.y.push_back(T(ff::test::uniform(r, 0, 1)));
    P.z.push_back(T(ff::test::uniform(r, 0, 1)));
    for (auto& f : P.f) f.push_back(T(ff::test::uniform(r, -1, 1)));
  }
  for (int s = 0; s < 3; ++s) P.fptr[s] = P.f[s].data();
  return P;
}

template <class T>
void random_field(ff::vec_field<T>& a, ff::test::rng& r) {
  for (auto& c : a.c)
    for (auto& v : c) v = T(ff::test::uniform(r, -1, 1));
}

// The test's own cubic B-spline, in long double: the convolution of four unit boxes, by its
// truncated-power form sum_k (-1)^k C(4, k) (r + 2 - k)_+^3 / 6.
ld phi(ld r) {
  const ld c[5] = {1, -4, 6, -4, 1};
  ld s = 0;
  for (int k = 0; k < 5; ++k) {
    const ld t = r + 2 - k;
    if (t > 0) s += c[k] * t * t * t / 6;
  }
  return std::fabs(r) < 2 ? s : 0;
}

// psi(X) = sum_x phi phi phi((X - x)/h) A(x), every node, in long double (periodic images).
std::array<ld, 3> potential_at(const ff::vec_field<double>& A, int n, ld x, ld y, ld z) {
  std::array<ld, 3> s{0, 0, 0};
  auto w = [&](ld X, int i) {
    ld d = X * n - i;
    d -= n * std::round(d / n);
    return phi(d);
  };
  for (int k = 0; k < n; ++k) {
    const ld wz = w(z, k);
    if (wz == 0) continue;
    for (int j = 0; j < n; ++j) {
      const ld wy = w(y, j);
      if (wy == 0) continue;
      for (int i = 0; i < n; ++i) {
        const ld ww = w(x, i) * wy * wz;
        for (int c = 0; c < 3; ++c) s[c] += ww * A.c[c][A.g.at(i, j, k)];
      }
    }
  }
  return s;
}

std::array<double, 3> interp_one(const ff::vec_field<double>& A, double x, double y, double z) {
  double U[3] = {0, 0, 0};
  double* u[3] = {U, U + 1, U + 2};
  ff::ref::curl_interp(ff::view(std::as_const(A)), 1.0 / A.g.n, {&x, &y, &z, 1}, u);
  return {U[0], U[1], U[2]};
}

TEST(Divfree, InterpolantIsTheCurlOfTheInterpolatedPotential) {
  const int n = 12;
  ff::test::rng r(3);
  ff::vec_field<double> A(ff::make_shape<double>(n));
  random_field(A, r);
  const ld e = 1e-4L / n;
  for (int t = 0; t < 20; ++t) {
    const double x = ff::test::uniform(r, 0, 1), y = ff::test::uniform(r, 0, 1),
                 z = ff::test::uniform(r, 0, 1);
    auto d = [&](int ax, int c) {  // d psi_c / d x_ax, centred
      const ld dx = ax == 0 ? e : 0, dy = ax == 1 ? e : 0, dz = ax == 2 ? e : 0;
      return (potential_at(A, n, x + dx, y + dy, z + dz)[c] -
              potential_at(A, n, x - dx, y - dy, z - dz)[c]) /
             (2 * e);
    };
    const ld want[3] = {d(1, 2) - d(2, 1), d(2, 0) - d(0, 2), d(0, 1) - d(1, 0)};
    const auto U = interp_one(A, x, y, z);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(U[c], double(want[c]), 1e-6 * n) << t << " " << c;
  }
}

// Divergence by centred differences of step e of the interpolated velocity at X, and the sum of
// the magnitudes of its three terms (the scale it must be small against).
template <class F>
std::pair<double, double> fd_divergence(F&& U, double x, double y, double z, double e) {
  const double t[3] = {U(x + e, y, z)[0] - U(x - e, y, z)[0], U(x, y + e, z)[1] - U(x, y - e, z)[1],
                       U(x, y, z + e)[2] - U(x, y, z - e)[2]};
  return {(t[0] + t[1] + t[2]) / (2 * e),
          (std::abs(t[0]) + std::abs(t[1]) + std::abs(t[2])) / (2 * e)};
}

TEST(Divfree, InterpolatedVelocityIsDivergenceFreeEverywhere) {
  const int n = 16;
  ff::test::rng r(5);
  ff::vec_field<double> A(ff::make_shape<double>(n)), u(A.g);
  random_field(A, r), random_field(u, r);
  auto curl = [&](double x, double y, double z) { return interp_one(A, x, y, z); };
  auto paper = [&](double x, double y, double z) {
    double U[3] = {0, 0, 0};
    double* p[3] = {U, U + 1, U + 2};
    ff::ref::interp(ff::kernel_kind::cosine, ff::view(std::as_const(u)), 1.0 / n, {&x, &y, &z, 1},
                    p);
    return std::array<double, 3>{U[0], U[1], U[2]};
  };
  // e = 1e-4 h: the difference quotient's truncation error ~ 10 e^2 (1e-7 of the terms), its
  // round-off ~ 1e-16 / 1e-4 (1e-12 of them). The paper's interpolant: O(1) of its terms.
  const double e = 1e-4 / n;
  double worst = 0, paper_least = 1e300;
  for (int t = 0; t < 40; ++t) {
    const double x = ff::test::uniform(r, 0, 1), y = ff::test::uniform(r, 0, 1),
                 z = ff::test::uniform(r, 0, 1);
    const auto d = fd_divergence(curl, x, y, z, e), p = fd_divergence(paper, x, y, z, e);
    worst = std::max(worst, std::abs(d.first) / d.second);
    paper_least = std::min(paper_least, std::abs(p.first) / p.second);
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(paper_least, 1e-3);
}

template <class T>
void apply_m(const ff::vec_field<T>& in, ff::vec_field<T>& out, bool simd = false) {
  ff::vector_potential<T> M(in.g, simd);
  M.forward(ff::view(in), 0, in.g.n);
  M.columns(0, in.g.n);
  M.inverse(ff::view(out), 0, in.g.n);
}

TEST(Divfree, PotentialIsSymmetric) {  // <M a, b> = <a, M b>: spreading is M itself
  const int n = 12;
  ff::test::rng r(4);
  ff::vec_field<double> a(ff::make_shape<double>(n)), b(a.g), Ma(a.g), Mb(a.g);
  random_field(a, r), random_field(b, r);
  apply_m(a, Ma), apply_m(b, Mb);
  ld x = 0, y = 0, m = 0;
  for (int s = 0; s < 3; ++s)
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const auto q = a.g.at(i, j, k);
          x += ld(Ma.c[s][q]) * b.c[s][q], y += ld(a.c[s][q]) * Mb.c[s][q];
          m += std::fabs(ld(Ma.c[s][q]) * b.c[s][q]);
        }
  EXPECT_LT(std::fabs(x - y) / m, 1e-14);
}

// The symbol's SIMD twin against ref:: through the whole M (rows with and without a Nyquist
// mode, n not a multiple of the lanes), double and float.
template <class T>
void m_simd_vs_ref(int n) {
  ff::test::rng r(n);
  ff::vec_field<T> a(ff::make_shape<T>(n)), ref(a.g), simd(a.g);
  random_field(a, r);
  apply_m(a, ref, false), apply_m(a, simd, true);
  const double scale = ff::test::max_abs(ref.c[0]) + ff::test::max_abs(ref.c[1]);
  EXPECT_GT(scale, 0);
  for (int s = 0; s < 3; ++s)
    EXPECT_LT(ff::test::max_diff(ref.c[s], simd.c[s]), 100 * ff::test::eps<T>() * scale) << n;
}
TEST(Divfree, PotentialSymbolSimdMatchesRef) {
  for (int n : {8, 16, 30, 34, 40})
    m_simd_vs_ref<double>(n), m_simd_vs_ref<float>(n);  // lanes: 8, 16
}

// inverse() with add (the spreading's w += M g + c, plane by plane): the plain M, then the add,
// at the nodes and nothing else (the rows' padding stays as it was). Bit for bit: the same sums.
TEST(Divfree, InverseAddIsThePlainPotentialAdded) {
  const int n = 16;
  ff::test::rng r(11);
  ff::vec_field<double> g(ff::make_shape<double>(n)), w(g.g), m(g.g);
  random_field(g, r), random_field(w, r);
  for (int s = 0; s < 3; ++s)
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j) w.c[s][g.g.at(n, j, k)] = 7.0;  // a padding slot
  apply_m(g, m, true);
  const double add[3] = {0.25, -1.5, 3.0};
  ff::vec_field<double> out(g.g);
  for (int s = 0; s < 3; ++s) std::copy(w.c[s].begin(), w.c[s].end(), out.c[s].begin());
  ff::vector_potential<double> M(g.g, true, 2);
  M.forward(ff::view(std::as_const(g)), 0, n);
  M.columns(0, n);
  M.inverse(ff::view(out), 0, n / 2, 0, add), M.inverse(ff::view(out), n / 2, n, 1, add);
  for (int s = 0; s < 3; ++s)
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
          const auto q = g.g.at(i, j, k);
          ASSERT_EQ(out.c[s][q], w.c[s][q] + (m.c[s][q] + add[s])) << s << " " << q;
        }
        EXPECT_EQ(out.c[s][g.g.at(n, j, k)], 7.0);
      }
}

template <class T>
T power_gap(bool simd, int n, int k0, int k1, ff::test::rng& r) {
  const auto g = ff::make_shape<T>(n);
  ff::vec_field<T> A(g), G(g);
  random_field(A, r);
  pts<T> P = random_points<T>(300, r);
  std::vector<T> U[3];
  for (auto& c : U) c.assign(P.x.size(), T(0));
  T* u[3] = {U[0].data(), U[1].data(), U[2].data()};
  const T h = T(1) / n;
  if (simd) {
    ff::simd::curl_interp(ff::view(std::as_const(A)), h, P.view(), u, k0, k1);
    ff::simd::curl_spread(P.view(), P.fp(), h, T(1), ff::view(G), k0, k1);
  } else {
    ff::ref::curl_interp(ff::view(std::as_const(A)), h, P.view(), u, k0, k1);
    ff::ref::curl_spread(P.view(), P.fp(), h, T(1), ff::view(G), k0, k1);
  }
  ld fu = 0, ga = 0, mag = 0;
  for (size_t p = 0; p < P.x.size(); ++p)
    for (int s = 0; s < 3; ++s)
      fu += ld(P.f[s][p]) * U[s][p], mag += std::fabs(ld(P.f[s][p]) * U[s][p]);
  for (int s = 0; s < 3; ++s)
    for (size_t q = 0; q < A.c[s].size(); ++q) ga += ld(G.c[s][q]) * A.c[s][q];
  return T(std::fabs(fu - ga * h * h * h) / mag);
}

TEST(Divfree, PowerIdentityToRoundOff) {  // (43) for the pair: sum f.U = sum g.A h^3
  ff::test::rng r(9);
  for (bool simd : {false, true}) {
    EXPECT_LT(power_gap<double>(simd, 16, 0, 16, r), 1e-13) << simd;
    EXPECT_LT(power_gap<double>(simd, 14, 3, 9, r), 1e-13) << simd;
    EXPECT_LT(power_gap<float>(simd, 16, 0, 16, r), 1e-5) << simd;
  }
}

TEST(Divfree, ConstantPotentialMovesNothing) {
  ff::test::rng r(2);
  ff::vec_field<double> A(ff::make_shape<double>(16));
  for (int c = 0; c < 3; ++c) std::fill(A.c[c].begin(), A.c[c].end(), 1.5 + c);
  for (int t = 0; t < 30; ++t) {
    const auto U = interp_one(A, ff::test::uniform(r, 0, 1), ff::test::uniform(r, 0, 1),
                              ff::test::uniform(r, 0, 1));
    for (double v : U) EXPECT_LT(std::abs(v), 1e-13 * 16);
  }
}

// The whole pair on a lattice field: A = M u (vector_potential.hpp), then U = curl interp A: a
// divergence-free trigonometric field is reproduced to O(h^2); and M is symmetric.
TEST(Divfree, PairReproducesASmoothDivergenceFreeField) {
  double err[2];
  for (int t = 0; t < 2; ++t) {
    const int n = t ? 64 : 32;
    const auto g = ff::make_shape<double>(n);
    const double h = 1.0 / n;
    ff::vec_field<double> u(g), A(g);
    auto field = [](double x, double y, double z) {  // each component free of its own axis
      return std::array<double, 3>{std::sin(2 * M_PI * y), std::cos(2 * M_PI * (x + z)),
                                   std::sin(2 * M_PI * x)};
    };
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const auto v = field(i * h, j * h, k * h);
          for (int s = 0; s < 3; ++s) u.c[s][g.at(i, j, k)] = v[s];
        }
    apply_m(u, A);
    ff::test::rng r(11);
    double e = 0;
    for (int p = 0; p < 50; ++p) {
      const double x = ff::test::uniform(r, 0, 1), y = ff::test::uniform(r, 0, 1),
                   z = ff::test::uniform(r, 0, 1);
      const auto U = interp_one(A, x, y, z), v = field(x, y, z);
      for (int s = 0; s < 3; ++s) e = std::max(e, std::abs(U[s] - v[s]));
    }
    err[t] = e;
  }
  EXPECT_LT(err[0], 0.05);
  EXPECT_NEAR(err[0] / err[1], 4.0, 0.6) << err[0] << " " << err[1];  // second order
}

// simd:: against ref:: where the SIMD path is awkward: points within 2h of every face (boxes
// that wrap, the scalar path), on nodes, many in one cell, the last batch partial, plane and
// row ranges, both precisions.
template <class T>
void simd_vs_ref(int n, int k0, int k1, int j0, int j1) {
  ff::test::rng r(n + k0);
  const auto g = ff::make_shape<T>(n);
  ff::vec_field<T> A(g), Fr(g), Fs(g);
  random_field(A, r);
  pts<T> P = random_points<T>(150, r);
  auto add = [&](double x, double y, double z) {
    P.x.push_back(T(x)), P.y.push_back(T(y)), P.z.push_back(T(z));
    for (auto& f : P.f) f.push_back(T(ff::test::uniform(r, -1, 1)));
  };
  for (int i = 0; i < 40; ++i) {
    const double a = ff::test::uniform(r, -2.0 / n, 2.0 / n), u = ff::test::uniform(r, 0, 1);
    add(std::fmod(1 + a, 1.0), u, 0.5), add(u, std::fmod(1 + a, 1.0), u),
        add(0.3, u, std::fmod(1 + a, 1.0));
  }
  for (int i = 0; i < 30; ++i)
    add(double(i % n) / n, 0.25, 0.37 + 0.1 / n * ff::test::uniform(r, 0, 1));
  for (int s = 0; s < 3; ++s) P.fptr[s] = P.f[s].data();
  const int np = int(P.x.size());
  std::vector<T> Ur[3], Us[3];
  for (int s = 0; s < 3; ++s) Ur[s].assign(np, 0), Us[s].assign(np, 0);
  T* ur[3] = {Ur[0].data(), Ur[1].data(), Ur[2].data()};
  T* us[3] = {Us[0].data(), Us[1].data(), Us[2].data()};
  const T h = T(1) / n;
  ff::ref::curl_interp(ff::view(std::as_const(A)), h, P.view(), ur, k0, k1);
  ff::simd::curl_interp(ff::view(std::as_const(A)), h, P.view(), us, k0, k1);
  const double tol = 64 * ff::test::eps<T>() * n * 4;  // 64 terms of size <= n |A| h^-1 h
  for (int s = 0; s < 3; ++s) EXPECT_LT(ff::test::max_diff(Ur[s], Us[s]), tol) << s;
  ff::ref::curl_spread(P.view(), P.fp(), h, T(1), ff::view(Fr), k0, k1, j0, j1);
  ff::simd::curl_spread(P.view(), P.fp(), h, T(1), ff::view(Fs), k0, k1, j0, j1);
  const double ftol = 20 * tol * n * n * n;  // grad delta_h ~ n^4, up to ~20 points a node
  for (int s = 0; s < 3; ++s) {
    EXPECT_LT(ff::test::max_diff(Fr.c[s], Fs.c[s]), ftol) << s;
    EXPECT_GT(ff::test::max_abs(Fr.c[s]), 1.0);  // something was spread
  }
}

TEST(Divfree, SimdMatchesRef) {
  simd_vs_ref<double>(16, 0, 16, 0, 16);
  simd_vs_ref<double>(13 + 1, 3, 9, 2, 11);  // n = 14: not a multiple of the lanes
  simd_vs_ref<float>(16, 0, 16, 0, 16);
  simd_vs_ref<float>(18, 5, 17, 0, 18);
}

}  // namespace
