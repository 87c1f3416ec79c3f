// The delta coefficients of a batch of 64 points (simd::delta_coefficients) against
// ref::point_stencil: the weights to a few ulp, the nodes exactly, partial batches, both kernels.
#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "kernels/delta.hpp"

namespace {

template <class T>
void check(int n, ff::kernel_kind kind, int count) {
  std::mt19937 rng(n * 131 + count);
  std::uniform_real_distribution<double> u(-2.0 / n, 1 + 2.0 / n);  // past every face
  std::vector<T> x(count), y(count), z(count);
  for (int p = 0; p < count; ++p) x[p] = T(u(rng)), y[p] = T(u(rng)), z[p] = T(u(rng));
  if (count > 3) x[1] = T(0), y[2] = T(3) / T(n), z[3] = T(1);  // on nodes
  const auto g = ff::make_shape<T>(n);
  const T h = T(1) / T(n);
  const ff::point_view<T> X{x.data(), y.data(), z.data(), count};
  ff::simd::delta_batch<T> d;
  ff::ref::stencil<T> st;
  const double tol = 8 * std::numeric_limits<T>::epsilon();  // weights <= 1/2; cos vs sincos
  for (int first = 0; first < count; first += ff::batch_size) {
    ff::simd::delta_coefficients(kind, X, first, h, g, d);
    ASSERT_EQ(d.count, std::min(ff::batch_size, count - first));
    for (int p = 0; p < d.count; ++p) {
      ff::ref::point_stencil(kind, x[first + p], y[first + p], z[first + p], h, n, st);
      EXPECT_EQ(d.i0[p], st.i[0]);
      for (int a = 0; a < 4; ++a) {
        EXPECT_NEAR(d.wx[a][p], st.wx[a], tol);
        EXPECT_NEAR(d.wy[a][p], st.wy[a], tol);
        EXPECT_NEAR(d.wz[a][p], st.wz[a], tol);
        EXPECT_EQ(d.wq[p][a], d.wx[a][p]);
      }
      for (int c = 0; c < 4; ++c) {
        EXPECT_EQ(d.plane[c][p], st.k[c]);
        for (int b = 0; b < 4; ++b) EXPECT_EQ(d.row(b, c, p), g.at(st.i[0], st.j[b], st.k[c]));
      }
    }
  }
}

TEST(DeltaSimd, BatchesMatchTheReferenceStencil) {
  for (auto kind : {ff::kernel_kind::cosine, ff::kernel_kind::peskin4, ff::kernel_kind::bspline3})
    for (int n : {8, 24, 64})
      for (int count : {1, 63, 64, 150})
        check<double>(n, kind, count), check<float>(n, kind, count);
}

}  // namespace

// The range-reduction-free sin/cos of the cosine kernel's weights: within 2 ulp of the long
// double functions over [0, 1], including both ends and the swap at 1/2.
template <class T>
void check_sincos_quarter() {
  constexpr int W = ff::simd::width<T>;
  alignas(64) T f[W], s[W], c[W];
  const int N = 4096;
  for (int i0 = 0; i0 <= N; i0 += W) {
    for (int l = 0; l < W; ++l) f[l] = T(std::min(i0 + l, N)) / T(N);
    const auto sc = ff::simd::sincos_quarter<T>(ff::simd::load_a(f));
    sc.first.store_aligned(s), sc.second.store_aligned(c);
    for (int l = 0; l < W; ++l) {
      const long double th = 3.14159265358979323846264338327950288L / 2 * f[l];
      EXPECT_NEAR(s[l], std::sin(th), 2 * std::numeric_limits<T>::epsilon()) << f[l];
      EXPECT_NEAR(c[l], std::cos(th), 2 * std::numeric_limits<T>::epsilon()) << f[l];
    }
  }
}
TEST(DeltaSimd, SinCosQuarterIsWithinTwoUlp) {
  check_sincos_quarter<double>();
  check_sincos_quarter<float>();
}

namespace {
// simd::fmadd rounds once: (1 + e)(1 - e) - 1 = -e^2 exactly, which a multiply then an add
// rounds to 0. Full-width batches (AVX-512 here, where xsimd 8.1's fma is not fused) and quads.
template <class V>
void expect_fused() {
  using T = typename V::value_type;
  const T e = T(1) / T(1 << (sizeof(T) == 8 ? 30 : 14));
  const V r = ff::simd::fmadd(V(T(1) + e), V(T(1) - e), V(T(-1)));
  for (std::size_t l = 0; l < V::size; ++l) EXPECT_EQ(r.get(l), -e * e) << "lane " << l;
}
}  // namespace

TEST(Fmadd, RoundsOnce) {
  expect_fused<ff::simd::vec<double>>();
  expect_fused<ff::simd::vec<float>>();
  expect_fused<ff::simd::quad<double>>();
  expect_fused<ff::simd::quad<float>>();
}
