// Divergence and gradient correction (51)-(52): the SIMD versions against ref:: on awkward sizes.
#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "kernels/stencil.hpp"

namespace {

template <class T>
void fill(ff::vec_field<T>& u, ff::scalar_field<T>& p, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> d(-1, 1);
  for (auto& c : u.c)
    for (auto& v : c) v = T(d(rng));
  for (auto& v : p.v) v = T(d(rng));
}

// Each output is c * (sum of 3 differences of O(1) values): the same operations in the same
// order in both versions, so they agree to a few ulp of c * 6 max|u| (FMA contraction aside).
template <class T>
void check(int n, bool padded) {
  const auto g = ff::make_shape<T>(n, padded);
  ff::vec_field<T> u(g);
  ff::scalar_field<T> p(g), dr(g), ds(g);
  fill(u, p, 10 + n);
  const T h = T(1) / T(n), c = T(0.7) / (T(2) * h);
  const double tol = 8 * std::numeric_limits<T>::epsilon() * double(c) * 6;
  ff::ref::divergence(ff::view(std::as_const(u)), h, T(0.7), dr.data(), 1, n - 1);
  ff::simd::divergence(ff::view(std::as_const(u)), h, T(0.7), ds.data(), 1, n - 1);
  ff::vec_field<T> ur = u, us = u;
  ff::ref::grad_correct(p.data(), h, T(0.7), ff::view(ur));
  ff::simd::grad_correct(p.data(), h, T(0.7), ff::view(us));
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const auto q = g.at(i, j, k);
        ASSERT_NEAR(ds.v[q], dr.v[q], tol) << n << " " << i << " " << j << " " << k;
        if (k == 0 || k == n - 1) {  // outside the plane range
          ASSERT_EQ(ds.v[q], T(0));
        }
        for (int s = 0; s < 3; ++s)
          ASSERT_NEAR(us.c[s][q], ur.c[s][q], tol + 4 * std::numeric_limits<T>::epsilon());
      }
}

TEST(Stencil, SimdMatchesRef) {
  for (int n : {8, 24, 40, 48, 64}) check<double>(n, true), check<float>(n, true);
  for (int n : {10, 24, 32}) check<double>(n, false), check<float>(n, false);
}

}  // namespace
