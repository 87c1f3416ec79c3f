// The regularized delta functions (39)-(40): the moment conditions of the 1D kernels, the
// stencil weights of a point and their periodic wrap. Truth: the moment identities and, for the
// cosine kernel, the closed form of its first moment.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "kernels/delta.hpp"
#include "test_util.hpp"

namespace {

using namespace ff;
using test::rel_tol;

const kernel_kind kinds[] = {kernel_kind::cosine, kernel_kind::peskin4};

// Shifts r: random ones in [-3, 3] and some special values.
template <class T>
std::vector<T> shifts() {
  std::vector<T> r = {T(0), T(0.25), T(0.5), T(1), T(-1), T(1e-7), T(1) - T(1e-6), T(-2.5)};
  test::rng g(11);
  for (int i = 0; i < 2000; ++i) r.push_back(T(test::uniform(g, -3, 3)));
  return r;
}

// sum over integers j (of the given parity, -1 for all) of pow(r - j) * phi(r - j)^q
template <class T>
double lattice_sum(kernel_kind kind, T r, int power, int q, int parity = -1) {
  double s = 0;
  for (int j = -6; j <= 6; ++j) {
    if (parity >= 0 && test::pmod(j, 2) != parity) continue;
    const T d = r - T(j);
    s += std::pow(double(d), power) * std::pow(double(ref::phi(kind, d)), q);
  }
  return s;
}

template <class T>
class DeltaTest : public ::testing::Test {};
using real_types = ::testing::Types<float, double>;
TYPED_TEST_SUITE(DeltaTest, real_types);

TYPED_TEST(DeltaTest, PartitionOfUnity) {
  using T = TypeParam;
  for (auto kind : kinds)
    for (T r : shifts<T>()) EXPECT_NEAR(lattice_sum(kind, r, 0, 1), 1.0, rel_tol<T>()) << r;
}

TYPED_TEST(DeltaTest, EvenAndOddSumsAreHalf) {
  using T = TypeParam;
  for (auto kind : kinds)
    for (T r : shifts<T>()) {
      EXPECT_NEAR(lattice_sum(kind, r, 0, 1, 0), 0.5, rel_tol<T>()) << r;
      EXPECT_NEAR(lattice_sum(kind, r, 0, 1, 1), 0.5, rel_tol<T>()) << r;
    }
}

TYPED_TEST(DeltaTest, SumOfSquaresIsThreeEighths) {
  using T = TypeParam;
  for (auto kind : kinds)
    for (T r : shifts<T>()) EXPECT_NEAR(lattice_sum(kind, r, 0, 2), 0.375, rel_tol<T>()) << r;
}

TYPED_TEST(DeltaTest, Peskin4FirstMomentVanishes) {
  using T = TypeParam;
  for (T r : shifts<T>()) EXPECT_NEAR(lattice_sum(kernel_kind::peskin4, r, 1, 1), 0, rel_tol<T>());
}

// sum_j (r-j) phi(r-j) = f - 1/2 + (cos(pi f/2) - sin(pi f/2))/2, f = r - floor(r): nonzero,
// largest (about 0.0211) near f = 0.213. This tells the two kernels apart.
// The cubic B-spline (the divergence-free interaction's kernel): partition of unity, zero first
// moment and the constant second moment 1/3 at every offset (what makes the curl of its
// interpolant second order), and its values against the truncated-power form, computed here.
TYPED_TEST(DeltaTest, BsplineMomentsAndValues) {
  using T = TypeParam;
  const kernel_kind b = kernel_kind::bspline3;
  for (T r : shifts<T>()) {
    EXPECT_NEAR(lattice_sum(b, r, 0, 1), 1.0, rel_tol<T>()) << r;
    EXPECT_NEAR(lattice_sum(b, r, 1, 1), 0.0, rel_tol<T>()) << r;
    EXPECT_NEAR(lattice_sum(b, r, 2, 1), 1.0 / 3, 10 * rel_tol<T>()) << r;
  }
  const double c[5] = {1, -4, 6, -4, 1};
  for (double r = -2.5; r <= 2.5; r += 0.0625) {
    double want = 0;
    for (int k = 0; k < 5; ++k) want += r + 2 - k > 0 ? c[k] * std::pow(r + 2 - k, 3) / 6 : 0;
    if (std::abs(r) >= 2) want = 0;
    EXPECT_NEAR(double(ref::phi(b, T(r))), want, rel_tol<T>()) << r;
  }
}

TYPED_TEST(DeltaTest, CosineFirstMomentIsNotZero) {
  using T = TypeParam;
  double largest = 0;
  for (T r : shifts<T>()) {
    const double f = double(r) - std::floor(double(r));
    const double m1 = f - 0.5 + (std::cos(M_PI * f / 2) - std::sin(M_PI * f / 2)) / 2;
    EXPECT_NEAR(lattice_sum(kernel_kind::cosine, r, 1, 1), m1, rel_tol<T>()) << r;
    largest = std::max(largest, std::abs(lattice_sum(kernel_kind::cosine, r, 1, 1)));
  }
  EXPECT_GT(largest, 0.02);
  EXPECT_LT(largest, 0.0212);
}

TYPED_TEST(DeltaTest, SupportSymmetryAndValues) {
  using T = TypeParam;
  for (auto kind : kinds) {
    for (T r : {T(2), T(2.0001), T(3), T(17.5), T(1e6)}) {
      EXPECT_EQ(ref::phi(kind, r), T(0)) << r;
      EXPECT_EQ(ref::phi(kind, -r), T(0)) << r;
    }
    for (T r : shifts<T>()) {
      EXPECT_EQ(ref::phi(kind, r), ref::phi(kind, -r)) << r;
      if (std::abs(r) < T(1.999)) {
        EXPECT_GT(ref::phi(kind, r), T(0)) << r;
      }
    }
    EXPECT_NEAR(ref::phi(kind, T(0)), 0.5, rel_tol<T>());
    EXPECT_NEAR(ref::phi(kind, T(1)), 0.25, rel_tol<T>());
    EXPECT_NEAR(ref::phi(kind, T(1) - T(1e-6)), ref::phi(kind, T(1) + T(1e-6)), 1e-5);
    EXPECT_NEAR(ref::phi(kind, T(2) - T(1e-6)), 0, 1e-5);  // continuous at the support's edge
  }
}

TYPED_TEST(DeltaTest, AxisWeightsAreTheKernelAtTheFourNodes) {
  using T = TypeParam;
  std::vector<T> s = {T(0), T(5), T(-3), T(0.5), T(-0.5), T(7) - T(1e-5), T(31.999)};
  test::rng g(5);
  for (int i = 0; i < 1000; ++i) s.push_back(T(test::uniform(g, -40, 40)));
  for (auto kind : kinds)
    for (T x : s) {
      T w[4];
      const int i0 = ref::axis_weights(kind, x, w);
      ASSERT_EQ(i0, int(std::floor(double(x))) - 1) << x;
      const double xd = double(x);
      for (int j = 0; j < 4; ++j) EXPECT_NEAR(w[j], ref::phi(kind, xd - (i0 + j)), rel_tol<T>());
      // the nodes just outside the four carry no weight
      EXPECT_EQ(ref::phi(kind, xd - (i0 - 1)), 0.0) << x;
      EXPECT_EQ(ref::phi(kind, xd - (i0 + 4)), 0.0) << x;
    }
}

// Per axis, the weight a node i of the periodic lattice receives is the sum of the kernel over
// the periodic images of the point: sum_m phi(x/h - i - m n).
template <class T>
void expect_periodic_axis(kernel_kind kind, T x, T h, int n, const int idx[4], const T w[4]) {
  std::vector<double> got(n, 0.0);
  for (int a = 0; a < 4; ++a) {
    ASSERT_GE(idx[a], 0);
    ASSERT_LT(idx[a], n);
    EXPECT_EQ(idx[a], test::pmod(int(std::floor(double(x / h))) - 1 + a, n)) << x;
    got[idx[a]] += w[a];
  }
  for (int i = 0; i < n; ++i) {
    double want = 0;
    for (int m = -4; m <= 4; ++m) want += ref::phi(kind, double(x) / double(h) - i - m * n);
    EXPECT_NEAR(got[i], want, rel_tol<T>()) << "x = " << x << " node " << i;
  }
}

TYPED_TEST(DeltaTest, PointStencilWrapsPeriodically) {
  using T = TypeParam;
  const int n = 16;
  const T h = T(1) / T(n);
  const std::vector<T> coords = {T(0),           T(1e-4),  h / 2,    h,           T(2) * h,
                                 T(1) - T(1e-4), T(1) - h, T(-0.01), -T(1.5) * h, T(1),
                                 T(1.02),        T(2.3),   T(-1.3),  T(0.5)};
  for (auto kind : kinds)
    for (std::size_t p = 0; p < coords.size(); ++p) {
      const T x = coords[p], y = coords[(p + 3) % coords.size()],
              z = coords[(p + 7) % coords.size()];
      ref::stencil<T> st;
      ref::point_stencil(kind, x, y, z, h, n, st);
      expect_periodic_axis(kind, x, h, n, st.i, st.wx);
      expect_periodic_axis(kind, y, h, n, st.j, st.wy);
      expect_periodic_axis(kind, z, h, n, st.k, st.wz);
    }
}

TEST(Delta, PlaneIndexIsTheFloorModN) {
  const int n = 16;
  const double h = 1.0 / n;
  for (int K = -5; K < n + 5; ++K)
    for (double frac : {0.0, 0.5, 0.999}) {
      EXPECT_EQ(ref::plane_index((K + frac) * h, h, n), test::pmod(K, n)) << K << " " << frac;
    }
}

}  // namespace
