// Interpolation (41) and spreading (42) are adjoint (the power identity (43)); spreading
// conserves force; interpolation reproduces constants (and, for Peskin's kernel, linear
// functions); plane ranges and padded strides do not change the result.
#include <gtest/gtest.h>

#include <utility>
#include <vector>

#include "kernels/interp.hpp"
#include "kernels/spread.hpp"
#include "test_util.hpp"

namespace {

using namespace ff;
using test::ld;
using test::rel_tol;

const kernel_kind kinds[] = {kernel_kind::cosine, kernel_kind::peskin4};

template <class T>
struct cloud {
  std::vector<T> x, y, z, f[3], U[3];
  point_view<T> points() const { return {x.data(), y.data(), z.data(), int(x.size())}; }
  void add(T px, T py, T pz, test::rng& g) {
    x.push_back(px), y.push_back(py), z.push_back(pz);
    for (auto& c : f) c.push_back(T(test::uniform(g, -1, 1)));
    for (auto& c : U) c.push_back(T(0));
  }
  void clear_U() {
    for (auto& c : U) std::fill(c.begin(), c.end(), T(0));
  }
  std::array<T*, 3> Up() { return {U[0].data(), U[1].data(), U[2].data()}; }
  std::array<const T*, 3> fp() const { return {f[0].data(), f[1].data(), f[2].data()}; }
};

// Random points in the box, points within 2h of the faces (some just outside), lattice nodes.
template <class T>
cloud<T> make_cloud(int n, test::rng& g) {
  const double h = 1.0 / n;
  cloud<T> c;
  for (int p = 0; p < 60; ++p)
    c.add(T(test::uniform(g, 0, 1)), T(test::uniform(g, 0, 1)), T(test::uniform(g, 0, 1)), g);
  auto near_face = [&] {
    const double t = test::uniform(g, 0, 2 * h);
    const int side = int(test::uniform(g, 0, 4));
    return T(side == 0 ? t : side == 1 ? 1 - t : side == 2 ? -t / 4 : 1 + t / 4);
  };
  for (int p = 0; p < 40; ++p) c.add(near_face(), near_face(), T(test::uniform(g, 0, 1)), g);
  for (int p = 0; p < 20; ++p) c.add(T(test::uniform(g, 0, 1)), near_face(), near_face(), g);
  for (int p = 0; p < 12; ++p) {
    const int i = p % n, j = (5 * p) % n, k = n - 1 - p % n;
    c.add(T(i * h), T(j * h), T(k * h), g);
  }
  return c;
}

template <class T>
void run_interp(kernel_kind kind, const vec_field<T>& u, cloud<T>& c, int k0 = 0, int k1 = -1) {
  auto U = c.Up();
  ref::interp(kind, view(u), T(1) / T(u.g.n), c.points(), U.data(), k0, k1);
}

template <class T>
void run_spread(kernel_kind kind, const cloud<T>& c, vec_field<T>& F, int k0 = 0, int k1 = -1) {
  auto f = c.fp();
  ref::spread(kind, c.points(), f.data(), T(1) / T(F.g.n), T(1), view(F), k0, k1);
}

// max over the lattice (padding excluded) of |a - b| for all three components
template <class T>
double lattice_diff(const vec_field<T>& a, const vec_field<T>& b) {
  double m = 0;
  const int n = a.g.n;
  for (int s = 0; s < 3; ++s)
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
          m = std::max(m, double(std::abs(a[s][a.g.at(i, j, k)] - b[s][b.g.at(i, j, k)])));
  return m;
}

template <class T>
double max_abs_field(const vec_field<T>& a) {
  double m = 0;
  for (const auto& c : a.c) m = std::max(m, test::max_abs(c));
  return m;
}

template <class T>
class InterpSpreadTest : public ::testing::Test {};
using real_types = ::testing::Types<float, double>;
TYPED_TEST_SUITE(InterpSpreadTest, real_types);

// sum_p f_p . U_p == sum_x u(x) . F(x) h^3, relative to sum_p |f_p|_1 max|u| (a bound of each
// side).
TYPED_TEST(InterpSpreadTest, PowerIdentity) {
  using T = TypeParam;
  for (int n : {8, 12})
    for (auto kind : kinds) {
      test::rng g(100 + n);
      vec_field<T> u(make_shape<T>(n)), F(make_shape<T>(n));
      test::fill_random(u, g);
      cloud<T> c = make_cloud<T>(n, g);
      run_interp(kind, u, c);
      run_spread(kind, c, F);
      const ld h3 = ld(1) / (ld(n) * n * n);
      ld lhs = 0, rhs = 0, fsum = 0;
      for (int s = 0; s < 3; ++s) {
        for (std::size_t p = 0; p < c.x.size(); ++p) {
          lhs += ld(c.f[s][p]) * c.U[s][p];
          fsum += std::abs(ld(c.f[s][p]));
        }
        for (index_t q = 0; q < u.g.size(); ++q) rhs += ld(u[s][q]) * F[s][q] * h3;
      }
      EXPECT_LT(std::abs(lhs - rhs) / (fsum * max_abs_field(u)), rel_tol<T>()) << n;
    }
}

// A force f at one point spreads to a field whose integral sum_x F h^3 is f.
TYPED_TEST(InterpSpreadTest, SpreadingConservesForce) {
  using T = TypeParam;
  const int n = 8;
  test::rng g(7);
  cloud<T> all = make_cloud<T>(n, g);
  for (auto kind : kinds)
    for (std::size_t p = 0; p < all.x.size(); p += 7) {
      cloud<T> one;
      one.add(all.x[p], all.y[p], all.z[p], g);
      vec_field<T> F(make_shape<T>(n));
      run_spread(kind, one, F);
      for (int s = 0; s < 3; ++s) {
        ld total = 0;
        for (index_t q = 0; q < F.g.size(); ++q) total += ld(F[s][q]) / (ld(n) * n * n);
        EXPECT_NEAR(double(total), double(one.f[s][0]), rel_tol<T>()) << p;
      }
    }
}

TYPED_TEST(InterpSpreadTest, InterpolatesConstantsExactly) {
  using T = TypeParam;
  const int n = 8;
  const T value[3] = {T(1.5), T(-2), T(0.25)};
  test::rng g(3);
  vec_field<T> u(make_shape<T>(n));
  for (int s = 0; s < 3; ++s) std::fill(u.c[s].begin(), u.c[s].end(), value[s]);
  cloud<T> c = make_cloud<T>(n, g);
  for (auto kind : kinds) {
    c.clear_U();
    run_interp(kind, u, c);
    for (int s = 0; s < 3; ++s)
      for (T U : c.U[s]) EXPECT_NEAR(U, value[s], 2 * rel_tol<T>());
  }
}

// u_s(x) = x_s on the lattice: away from the wrap, Peskin's kernel (zero first moment) returns the
// point's coordinates; the cosine kernel misses by h times its first moment (up to 0.021 h).
TYPED_TEST(InterpSpreadTest, Peskin4ReproducesLinearFields) {
  using T = TypeParam;
  const int n = 16;
  const double h = 1.0 / n;
  vec_field<T> u(make_shape<T>(n));
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const index_t q = u.g.at(i, j, k);
        u[0][q] = T(i * h), u[1][q] = T(j * h), u[2][q] = T(k * h);
      }
  test::rng g(9);
  cloud<T> c;
  for (int p = 0; p < 100; ++p) {
    auto r = [&] { return T(test::uniform(g, 3 * h, 1 - 3 * h)); };
    c.add(r(), r(), r(), g);
  }
  double err[2] = {0, 0};
  for (int m = 0; m < 2; ++m) {
    c.clear_U();
    run_interp(kinds[m], u, c);
    for (std::size_t p = 0; p < c.x.size(); ++p) {
      err[m] = std::max(err[m], double(std::abs(c.U[0][p] - c.x[p])));
      err[m] = std::max(err[m], double(std::abs(c.U[1][p] - c.y[p])));
      err[m] = std::max(err[m], double(std::abs(c.U[2][p] - c.z[p])));
    }
  }
  EXPECT_LT(err[1], rel_tol<T>());
  EXPECT_GT(err[0], 0.01 * h);
}

TYPED_TEST(InterpSpreadTest, InterpPlaneRangesAddUp) {
  using T = TypeParam;
  const int n = 8;
  test::rng g(21);
  vec_field<T> u(make_shape<T>(n));
  test::fill_random(u, g);
  cloud<T> full = make_cloud<T>(n, g);
  for (auto kind : kinds) {
    full.clear_U();
    run_interp(kind, u, full);
    cloud<T> part = full;
    for (const auto& cuts : std::vector<std::vector<int>>{{0, 1, n}, {0, 5, n}, {0, 2, 5, 7, n}}) {
      part.clear_U();
      for (std::size_t r = 0; r + 1 < cuts.size(); ++r)
        run_interp(kind, u, part, cuts[r], cuts[r + 1]);
      for (int s = 0; s < 3; ++s)
        EXPECT_LT(test::max_diff(part.U[s], full.U[s]), rel_tol<T>() * max_abs_field(u));
    }
  }
}

TYPED_TEST(InterpSpreadTest, SpreadPlaneRangesAddUp) {
  using T = TypeParam;
  const int n = 8;
  test::rng g(22);
  cloud<T> c = make_cloud<T>(n, g);
  for (auto kind : kinds) {
    vec_field<T> full(make_shape<T>(n));
    run_spread(kind, c, full);
    for (int cut : {1, 3, n - 1}) {
      vec_field<T> part(make_shape<T>(n));
      run_spread(kind, c, part, 0, cut);
      for (int s = 0; s < 3; ++s)  // nothing written outside the planes of the range
        for (int k = cut; k < n; ++k)
          for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) EXPECT_EQ(part[s][part.g.at(i, j, k)], T(0));
      run_spread(kind, c, part, cut, n);
      EXPECT_LT(lattice_diff(part, full), rel_tol<T>() * max_abs_field(full)) << cut;
    }
  }
}

// One point's spread field is the tensor product of the periodized 1D kernels:
// F(i,j,k) h^3 = f Phi(x/h - i) Phi(y/h - j) Phi(z/h - k), Phi(r) = sum_m phi(r - m n).
TYPED_TEST(InterpSpreadTest, SpreadIsTensorProductOfPeriodicKernels) {
  using T = TypeParam;
  const int n = 8;
  auto Phi = [&](kernel_kind kind, double r) {
    double s = 0;
    for (int m = -3; m <= 3; ++m) s += ref::phi(kind, r - m * n);
    return s;
  };
  test::rng g(40);
  cloud<T> all = make_cloud<T>(n, g);
  for (auto kind : kinds)
    for (std::size_t p = 60; p < all.x.size(); p += 5) {  // the points near faces and on nodes
      cloud<T> one;
      one.add(all.x[p], all.y[p], all.z[p], g);
      vec_field<T> F(make_shape<T>(n));
      run_spread(kind, one, F);
      for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
          for (int i = 0; i < n; ++i) {
            const double w = Phi(kind, n * double(one.x[0]) - i) *
                             Phi(kind, n * double(one.y[0]) - j) *
                             Phi(kind, n * double(one.z[0]) - k);
            for (int s = 0; s < 3; ++s)
              EXPECT_NEAR(F[s][F.g.at(i, j, k)] / (n * n * n), one.f[s][0] * w, rel_tol<T>());
          }
    }
}

// The same lattice values in a padded and an unpadded layout give the same results, and spreading
// never writes into the padding.
TYPED_TEST(InterpSpreadTest, PaddedAndUnpaddedShapesAgree) {
  using T = TypeParam;
  const int n = 12;
  const grid_shape gp = make_shape<T>(n), gu = make_shape<T>(n, false);
  ASSERT_NE(gp.sy, gu.sy);  // the test needs a padded row stride
  test::rng g(31);
  vec_field<T> up(gp), uu(gu);
  test::fill_random(uu, g);
  for (int s = 0; s < 3; ++s)
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) up[s][gp.at(i, j, k)] = uu[s][gu.at(i, j, k)];
  cloud<T> cp = make_cloud<T>(n, g);
  for (auto kind : kinds) {
    cloud<T> cu = cp;
    cp.clear_U(), cu.clear_U();
    run_interp(kind, up, cp);
    run_interp(kind, uu, cu);
    for (int s = 0; s < 3; ++s) EXPECT_LT(test::max_diff(cp.U[s], cu.U[s]), rel_tol<T>());
    vec_field<T> Fp(gp), Fu(gu);
    run_spread(kind, cp, Fp);
    run_spread(kind, cu, Fu);
    EXPECT_LT(lattice_diff(Fp, Fu), rel_tol<T>() * max_abs_field(Fu));
    ld lattice_total = 0, all_total = 0;
    for (int s = 0; s < 3; ++s) {
      for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
          for (int i = 0; i < n; ++i) lattice_total += std::abs(ld(Fp[s][gp.at(i, j, k)]));
      for (T v : Fp.c[s]) all_total += std::abs(ld(v));
    }
    EXPECT_EQ(lattice_total, all_total);  // the padding stayed exactly zero
  }
}

}  // namespace
