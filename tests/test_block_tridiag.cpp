// The periodic block-tridiagonal 3x3 solve (76)/(80)-(85),
// -A_k Z_{k-1} + B_k Z_k - C_k Z_{k+1} = R_k (k mod np), against a dense 3np x 3np solve.
#include <gtest/gtest.h>

#include <vector>

#include "kernels/block_tridiag.hpp"
#include "test_util.hpp"

namespace {

using namespace ff;
using test::ld;
using test::rel_tol;

template <class T>
struct block_system {
  int np;
  std::vector<mat3<T>> A, B, C;
  explicit block_system(int n) : np(n), A(n), B(n), C(n) {}
  test::dense matrix() const {
    test::dense m(3 * np);
    for (int k = 0; k < np; ++k) {
      const int km = test::pmod(k - 1, np), kp = test::pmod(k + 1, np);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          m(3 * k + i, 3 * km + j) -= A[k].a[i][j];
          m(3 * k + i, 3 * k + j) += B[k].a[i][j];
          m(3 * k + i, 3 * kp + j) -= C[k].a[i][j];
        }
    }
    return m;
  }
};

template <class T>
mat3<T> random_mat(test::rng& g) {
  mat3<T> m;
  for (auto& row : m.a)
    for (T& v : row) v = T(test::uniform(g, -1, 1));
  return m;
}

// General blocks, block-row diagonally dominant: each diagonal entry of B_k exceeds the sum of
// the other magnitudes of its row of the big matrix by 0.5 .. 1.5.
template <class T>
block_system<T> random_general(int np, test::rng& g) {
  block_system<T> s(np);
  for (int k = 0; k < np; ++k) {
    s.A[k] = random_mat<T>(g), s.B[k] = random_mat<T>(g), s.C[k] = random_mat<T>(g);
    for (int i = 0; i < 3; ++i) {
      double off = 0;
      for (int j = 0; j < 3; ++j) {
        off += std::abs(s.A[k].a[i][j]) + std::abs(s.C[k].a[i][j]);
        if (j != i) off += std::abs(s.B[k].a[i][j]);
      }
      s.B[k].a[i][i] = T(off + test::uniform(g, 0.5, 1.5));
    }
  }
  return s;
}

// As in the Newton step: S_k symmetric positive semidefinite (rank 1, 2 or 3) of size ~scale,
// A_k = S_{k-1}, C_k = S_k, B_k = I + A_k + C_k.
template <class T>
block_system<T> paper_spd(int np, double scale, test::rng& g) {
  std::vector<mat3<T>> S(np);
  for (int k = 0; k < np; ++k) {
    const int rank = 1 + k % 3;
    mat3<T> M = random_mat<T>(g);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        ld v = 0;
        for (int r = 0; r < rank; ++r) v += ld(M.a[i][r]) * M.a[j][r];
        S[k].a[i][j] = T(scale * v);
      }
  }
  block_system<T> s(np);
  for (int k = 0; k < np; ++k) {
    s.A[k] = S[test::pmod(k - 1, np)];
    s.C[k] = S[k];
    s.B[k] = identity3<T>() + s.A[k] + s.C[k];
  }
  return s;
}

template <class T>
double solve_error(const block_system<T>& s, test::rng& g) {
  std::vector<vec3<T>> R(s.np), Z(s.np);
  std::vector<ld> r(3 * s.np);
  for (int k = 0; k < s.np; ++k) {
    R[k] = {T(test::uniform(g, -1, 1)), T(test::uniform(g, -1, 1)), T(test::uniform(g, -1, 1))};
    r[3 * k] = R[k].x, r[3 * k + 1] = R[k].y, r[3 * k + 2] = R[k].z;
  }
  ref::block_work<T> w;
  w.resize(s.np);
  ref::periodic_block_tridiag(s.np, s.A.data(), s.B.data(), s.C.data(), R.data(), Z.data(), w);
  const std::vector<ld> want = test::dense_solve(s.matrix(), r);
  std::vector<ld> got(3 * s.np);
  for (int k = 0; k < s.np; ++k)
    got[3 * k] = Z[k].x, got[3 * k + 1] = Z[k].y, got[3 * k + 2] = Z[k].z;
  return test::max_diff(got, want) / test::max_abs(want);
}

template <class T>
class BlockTridiagTest : public ::testing::Test {};
using real_types = ::testing::Types<float, double>;
TYPED_TEST_SUITE(BlockTridiagTest, real_types);

TYPED_TEST(BlockTridiagTest, GeneralDominantBlocksMatchDenseSolve) {
  using T = TypeParam;
  test::rng g(41);
  for (int np : {3, 4, 7, 50})
    for (int trial = 0; trial < 3; ++trial)
      EXPECT_LT(solve_error(random_general<T>(np, g), g), rel_tol<T>()) << "np = " << np;
}

TYPED_TEST(BlockTridiagTest, PaperSpdSystemsMatchDenseSolve) {
  using T = TypeParam;
  test::rng g(42);
  for (int np : {3, 4, 7, 50})
    for (int trial = 0; trial < 3; ++trial)
      EXPECT_LT(solve_error(paper_spd<T>(np, 1.0, g), g), rel_tol<T>()) << "np = " << np;
}

// Stiff links (lam G / ds ~ 100, as in a stiff Newton step): the condition number is up to
// ~1 + 4 * 3 * 100; the forward error is bounded by cond * eps times a modest factor.
TEST(BlockTridiag, StiffPaperSpdSystemsMatchDenseSolve) {
  test::rng g(43);
  for (int np : {3, 4, 7, 50})
    for (int trial = 0; trial < 3; ++trial) {
      const double cond = 1 + 4 * 3 * 100.0;
      EXPECT_LT(solve_error(paper_spd<double>(np, 100.0, g), g), 16 * test::eps<double>() * cond)
          << "np = " << np;
    }
}

}  // namespace
