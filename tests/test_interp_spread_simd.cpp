// The SIMD interpolation and spreading (separable and the paper's gather/scatter form) against
// ref:: on awkward inputs: grids not a multiple of the lanes, points on nodes and within 2h of
// every face, many points in one cell (scatter collisions), plane ranges, both kernels.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "kernels/interp.hpp"
#include "kernels/spread.hpp"

namespace {

template <class T>
struct points {
  std::vector<T> x, y, z, f[3];
  ff::point_view<T> view() const { return {x.data(), y.data(), z.data(), int(x.size())}; }
  void add(double a, double b, double c, std::mt19937& r) {
    std::uniform_real_distribution<double> d(-1, 1);
    x.push_back(T(a)), y.push_back(T(b)), z.push_back(T(c));
    for (auto& v : f) v.push_back(T(d(r)));
  }
};

template <class T>
points<T> awkward_points(int n, std::mt19937& r) {
  std::uniform_real_distribution<double> u(0, 1), e(-2.0 / n, 2.0 / n);
  points<T> P;
  for (int i = 0; i < 150; ++i) P.add(u(r), u(r), u(r), r);  // anywhere
  for (int i = 0; i < 60; ++i) {                             // within 2h of a face, both sides
    const double a = e(r), b = 1 + e(r);
    P.add(a, u(r), u(r), r), P.add(u(r), b, u(r), r), P.add(u(r), u(r), a, r), P.add(b, b, a, r);
  }
  for (int i = 0; i < 20; ++i) P.add(double(i % n) / n, double((3 * i) % n) / n, 0.0, r);  // nodes
  const double c = 0.37;
  for (int i = 0; i < 70; ++i) P.add(c + 0.2 * u(r) / n, c + 0.2 * u(r) / n, c + 0.2 * u(r) / n, r);
  // One row of cells, x stepping by 0.31 h through the face x = 1: successive points that share
  // their 16 rows and overlap along x, as in the solver's marker order, and boxes that wrap.
  const double y = (5.5 + 0.1 * u(r)) / n, z = (2.25 + 0.1 * u(r)) / n;
  for (int i = 0; i < 48; ++i) P.add(std::fmod(0.8 + 0.31 * i / n, 1.0), y, z, r);
  return P;  // 548 points: the last batch of 64 is partial
}

template <class T>
void random_field(ff::vec_field<T>& u, std::mt19937& r) {
  std::uniform_real_distribution<double> d(-1, 1);
  for (auto& c : u.c)
    for (auto& v : c) v = T(d(r));
}

template <class T>
void check(int n, ff::kernel_kind kind, int k0, int k1) {
  std::mt19937 r(n + 7 * int(kind));
  const auto g = ff::make_shape<T>(n);
  const T h = T(1) / T(n), eps = std::numeric_limits<T>::epsilon();
  ff::vec_field<T> u(g);
  random_field(u, r);
  const points<T> P = awkward_points<T>(n, r);
  const int np = int(P.x.size());
  // interpolation: every term w u is bounded by w max|u| and the weights sum to 1
  std::vector<T> Ur[3], Us[3], Ug[3];
  for (int s = 0; s < 3; ++s) Ur[s].assign(np, 0), Us[s].assign(np, 0), Ug[s].assign(np, 0);
  T* ur[3] = {Ur[0].data(), Ur[1].data(), Ur[2].data()};
  T* us[3] = {Us[0].data(), Us[1].data(), Us[2].data()};
  T* ug[3] = {Ug[0].data(), Ug[1].data(), Ug[2].data()};
  ff::ref::interp(kind, ff::view(std::as_const(u)), h, P.view(), ur, k0, k1);
  ff::simd::interp(kind, ff::view(std::as_const(u)), h, P.view(), us, k0, k1);
  if (k0 == 0 && k1 == n)
    ff::simd::interp_gather(kind, ff::view(std::as_const(u)), h, P.view(), ug);
  for (int s = 0; s < 3; ++s)
    for (int p = 0; p < np; ++p) {
      ASSERT_NEAR(Us[s][p], Ur[s][p], 32 * eps) << "interp n " << n << " p " << p;
      if (k0 == 0 && k1 == n) {
        ASSERT_NEAR(Ug[s][p], Ur[s][p], 32 * eps) << "gather n " << n << " p " << p;
      }
    }
  // Spreading: the terms c0 f wx wy wz of a node. Both versions round each term (and its sum) to a
  // few ulp of the sum of magnitudes `bound`; their weights differ by <= 2 eps absolute (cos of a
  // rounded argument vs sincos), worth <= 3 (2 eps) max(w)^2 <= 1.5 eps c0 |f| per point whose
  // box holds the node: `boxsum`.
  ff::vec_field<T> Fr(g), Fs(g), Fg(g), bound(g);
  std::vector<T> af[3];
  for (int s = 0; s < 3; ++s)
    for (T v : P.f[s]) af[s].push_back(std::abs(v));
  const T* f[3] = {P.f[0].data(), P.f[1].data(), P.f[2].data()};
  const T* fa[3] = {af[0].data(), af[1].data(), af[2].data()};
  ff::ref::spread(kind, P.view(), f, h, T(1), ff::view(Fr), k0, k1);
  ff::simd::spread(kind, P.view(), f, h, T(1), ff::view(Fs), k0, k1);
  ff::simd::spread_scatter(kind, P.view(), f, h, T(1), ff::view(Fg));
  ff::ref::spread(kind, P.view(), fa, h, T(1), ff::view(bound));
  ff::vec_field<T> boxsum(g);
  ff::ref::stencil<T> st;
  for (int p = 0; p < np; ++p) {
    ff::ref::point_stencil(kind, P.x[p], P.y[p], P.z[p], h, n, st);
    for (int c = 0; c < 4; ++c)
      for (int b = 0; b < 4; ++b)
        for (int a = 0; a < 4; ++a)
          for (int s = 0; s < 3; ++s)
            boxsum.c[s][g.at(st.i[a], st.j[b], st.k[c])] += af[s][p] / (h * h * h);
  }
  for (int s = 0; s < 3; ++s)
    for (ff::index_t q = 0; q < g.size(); ++q) {
      const double tol = 32 * eps * bound.c[s][q] + 2 * eps * boxsum.c[s][q];
      ASSERT_NEAR(Fs.c[s][q], Fr.c[s][q], tol) << "spread n " << n << " q " << q;
      if (k0 == 0 && k1 == n) {
        ASSERT_NEAR(Fg.c[s][q], Fr.c[s][q], tol) << "scatter " << q;
      }
    }
}

TEST(InterpSpreadSimd, MatchesRefDouble) {
  for (int n : {8, 24, 40, 48, 64})
    for (auto kind : {ff::kernel_kind::cosine, ff::kernel_kind::peskin4, ff::kernel_kind::bspline3})
      check<double>(n, kind, 0, n);
}

TEST(InterpSpreadSimd, MatchesRefFloat) {
  for (int n : {8, 24, 40, 64})
    for (auto kind : {ff::kernel_kind::cosine, ff::kernel_kind::peskin4, ff::kernel_kind::bspline3})
      check<float>(n, kind, 0, n);
}

TEST(InterpSpreadSimd, PlaneRanges) {
  check<double>(24, ff::kernel_kind::cosine, 3, 11);
  check<double>(24, ff::kernel_kind::cosine, 0, 1);
  check<float>(40, ff::kernel_kind::peskin4, 20, 40);
}

}  // namespace
