// Periodic tridiagonal systems a_j x_{j-1} + b_j x_j + c_j x_{j+1} = d_j (j mod n) against a
// dense Gaussian elimination, and the singular periodic Laplacian; both ways to find x_0 (after
// the back substitution, and from the forward sums); the lanes kernel against the scalar one.
#include <gtest/gtest.h>

#include <tuple>
#include <vector>

#include "kernels/tridiag.hpp"
#include "layout/aligned.hpp"
#include "test_util.hpp"

namespace {

using namespace ff;
using test::ld;
using test::rel_tol;

template <class T>
struct periodic_system {
  int n;
  std::vector<T> a, b, c, work;
  bool x0first = false;  // periodic_tridiag_*_x0first
  explicit periodic_system(int nn) : n(nn), a(nn), b(nn), c(nn), work(4 * nn) {}
  test::dense matrix() const {
    test::dense m(n);
    for (int j = 0; j < n; ++j) {
      m(j, test::pmod(j - 1, n)) += a[j];
      m(j, j) += b[j];
      m(j, test::pmod(j + 1, n)) += c[j];
    }
    return m;
  }
  void factor(bool singular = false) {
    if (x0first)
      ref::periodic_tridiag_factor_x0first(n, a.data(), b.data(), c.data(), work.data(), singular);
    else
      ref::periodic_tridiag_factor(n, a.data(), b.data(), c.data(), work.data(), singular);
  }
  std::vector<T> solve(std::vector<T> d) const {
    if (x0first)
      ref::periodic_tridiag_solve_x0first(n, a.data(), c.data(), work.data(), d.data());
    else
      ref::periodic_tridiag_solve(n, a.data(), c.data(), work.data(), d.data());
    return d;
  }
};

// Strictly diagonally dominant with margin in [0.5, 1.5], either sign on the diagonal.
template <class T>
periodic_system<T> random_dominant(int n, test::rng& g) {
  periodic_system<T> s(n);
  for (int j = 0; j < n; ++j) {
    s.a[j] = T(test::uniform(g, -1, 1));
    s.c[j] = T(test::uniform(g, -1, 1));
    const double sign = test::uniform(g, 0, 1) < 0.3 ? -1 : 1;
    s.b[j] = T(sign * (std::abs(s.a[j]) + std::abs(s.c[j]) + test::uniform(g, 0.5, 1.5)));
  }
  return s;
}

// The ADI line (50): a = -nu - gamma w, b = 1 + 2 nu, c = -nu + gamma w, |gamma w| < nu.
template <class T>
periodic_system<T> adi_line(int n, double nu, test::rng& g) {
  periodic_system<T> s(n);
  for (int j = 0; j < n; ++j) {
    const double gw = test::uniform(g, -0.9, 0.9) * nu;
    s.a[j] = T(-nu - gw), s.b[j] = T(1 + 2 * nu), s.c[j] = T(-nu + gw);
  }
  return s;
}

template <class T>
std::vector<T> random_vector(int n, test::rng& g) {
  std::vector<T> d(n);
  for (auto& v : d) v = T(test::uniform(g, -1, 1));
  return d;
}

template <class T>
void expect_matches_dense(const periodic_system<T>& s, test::rng& g, double tol) {
  const test::dense m = s.matrix();
  for (int rhs = 0; rhs < 4; ++rhs) {  // one factorization, several right-hand sides
    const std::vector<T> d = random_vector<T>(s.n, g);
    const std::vector<T> x = s.solve(d);
    const std::vector<ld> want = test::dense_solve(m, std::vector<ld>(d.begin(), d.end()));
    EXPECT_LT(test::max_diff(x, want) / test::max_abs(want), tol)
        << "n = " << s.n << " rhs " << rhs;
  }
}

template <class T>
class TridiagTest : public ::testing::Test {};
using real_types = ::testing::Types<float, double>;
TYPED_TEST_SUITE(TridiagTest, real_types);

TYPED_TEST(TridiagTest, DiagonallyDominantMatchesDenseSolve) {
  using T = TypeParam;
  test::rng g(1);
  for (bool x0first : {false, true})
    for (int n : {3, 4, 5, 17, 64}) {
      periodic_system<T> s = random_dominant<T>(n, g);
      s.x0first = x0first;
      s.factor();
      expect_matches_dense(s, g, rel_tol<T>());
    }
}

// Well conditioned: the symmetric part is at least I, the norm at most 1 + 4 nu.
TYPED_TEST(TridiagTest, AdiLinesMatchDenseSolve) {
  using T = TypeParam;
  test::rng g(2);
  for (bool x0first : {false, true})
    for (int n : {3, 4, 5, 17, 64})
      for (double nu : {0.1, 2.0}) {
        periodic_system<T> s = adi_line<T>(n, nu, g);
        s.x0first = x0first;
        s.factor();
        expect_matches_dense(s, g, rel_tol<T>());
      }
}

// a = c = 1, b = -2 (the periodic 1D Laplacian, null space = constants), zero-sum data: the
// result satisfies every equation, and up to a constant it is the zero-mean dense solution.
TYPED_TEST(TridiagTest, SingularPeriodicLaplacian) {
  using T = TypeParam;
  test::rng g(3);
  for (int n : {3, 4, 5, 17, 64, 3 + 1000, 4 + 1000, 17 + 1000, 64 + 1000}) {
    const bool x0first = n > 1000;  // the second pass: x_0 from the forward sums
    n = n % 1000;
    periodic_system<T> s(n);
    s.x0first = x0first;
    std::fill(s.a.begin(), s.a.end(), T(1));
    std::fill(s.b.begin(), s.b.end(), T(-2));
    std::fill(s.c.begin(), s.c.end(), T(1));
    s.factor(true);
    for (int rhs = 0; rhs < 3; ++rhs) {
      std::vector<T> d = random_vector<T>(n, g);
      ld mean = 0;
      for (T v : d) mean += v;
      for (T& v : d) v = T(v - mean / n);
      const std::vector<T> x = s.solve(d);
      const std::vector<ld> r = test::dense_matvec(s.matrix(), std::vector<ld>(x.begin(), x.end()));
      const double scale = 4 * test::max_abs(x) + test::max_abs(d);
      EXPECT_LT(test::max_diff(r, d) / scale, rel_tol<T>()) << "n = " << n;
      // zero-mean reference: rows 1..n-1 of the Laplacian and the row sum_j x_j = 0
      test::dense m = s.matrix();
      std::vector<ld> b(d.begin(), d.end());
      for (int j = 0; j < n; ++j) m(0, j) = 1;
      b[0] = 0;
      const std::vector<ld> want = test::dense_solve(m, b);
      ld xm = 0;
      for (T v : x) xm += v;
      std::vector<ld> xc(x.begin(), x.end());
      for (ld& v : xc) v -= xm / n;
      // forward error <= cond * backward error; cond = 1 / sin^2(pi/n) on the zero-mean space
      const double cond = 1 / std::pow(std::sin(M_PI / n), 2);
      EXPECT_LT(test::max_diff(xc, want) / test::max_abs(want), 64 * test::eps<T>() * cond)
          << "n = " << n;
    }
  }
}

}  // namespace

// The lanes kernel against the scalar factor and solve, lane by lane: the same arithmetic element
// by element, so bitwise the same solutions, both ways to find x_0; and with the correction left
// to the caller, x_0 in row 0 and x_m + x_0 z_m giving those solutions again.
template <class T>
void check_fused_lanes(int n, int nl, bool x0first) {
  test::rng g(n * 7 + nl);
  constexpr int W = simd::width<T>;
  ASSERT_EQ(nl % W, 0);
  using V = simd::vec<T>;
  std::vector<T, aligned_allocator<T>> a(n * nl), c(n * nl), rows(7 * n * nl);
  for (int q = 0; q < n * nl; ++q) {
    const double nu = test::uniform(g, 0.1, 2), gw = test::uniform(g, -0.9, 0.9) * nu;  // (50)
    a[q] = T(-nu - gw), c[q] = T(-nu + gw);
  }
  auto cf = [&](int m, int l) {  // b = 1 - a - c: diagonally dominant
    const V am = simd::load_a(a.data() + m * nl + l), cm = simd::load_a(c.data() + m * nl + l);
    return std::make_tuple(am, V(T(1)) - am - cm, cm);
  };
  std::vector<T, aligned_allocator<T>> d0[3], d2[3];
  std::vector<T> want[3];
  for (int s = 0; s < 3; ++s) {
    d0[s].resize(n * nl);
    for (auto& v : d0[s]) v = T(test::uniform(g, -1, 1));
    d2[s] = d0[s], want[s].assign(d0[s].begin(), d0[s].end());
  }
  for (int l = 0; l < nl; ++l) {  // the scalar kernel, line by line
    periodic_system<T> ps(n);
    ps.x0first = x0first;
    for (int m = 0; m < n; ++m) {
      const T am = a[m * nl + l], cm = c[m * nl + l];
      ps.a[m] = am, ps.b[m] = T(1) - am - cm, ps.c[m] = cm;
    }
    ps.factor();
    for (int s = 0; s < 3; ++s) {
      std::vector<T> d(n);
      for (int m = 0; m < n; ++m) d[m] = d0[s][m * nl + l];
      d = ps.solve(d);
      for (int m = 0; m < n; ++m) want[s][m * nl + l] = d[m];
    }
  }
  T *cp2 = rows.data(), *z2 = cp2 + n * nl, *acc = z2 + n * nl;
  T* p2[3] = {d2[0].data(), d2[1].data(), d2[2].data()};
  simd::lanes_factor_solve(n, nl, cf, cp2, z2, nl, p2, 3, nl, true, x0first, acc);
  for (int s = 0; s < 3; ++s)
    for (int q = 0; q < n * nl; ++q) ASSERT_EQ(d2[s][q], want[s][q]) << "s " << s << " q " << q;
  for (int s = 0; s < 3; ++s) d2[s] = d0[s];
  simd::lanes_factor_solve(n, nl, cf, cp2, z2, nl, p2, 3, nl, false, x0first, acc);
  for (int s = 0; s < 3; ++s)
    for (int m = 0; m < n; ++m)
      for (int l = 0; l < nl; ++l) {
        const int q = m * nl + l;
        const T x = m == 0 ? d2[s][l] : d2[s][q] + d2[s][l] * z2[q];
        ASSERT_EQ(x, want[s][q]) << "deferred: s " << s << " m " << m << " lane " << l;
      }
}

TYPED_TEST(TridiagTest, LanesAreTheScalarFactorAndSolve) {
  for (bool x0first : {false, true})
    for (int n : {8, 37, 128}) check_fused_lanes<TypeParam>(n, 2 * simd::width<TypeParam>, x0first);
}
