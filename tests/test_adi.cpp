// ADI sweeps (50): the SIMD sweep against ref::adi_sweep, every axis, awkward grid sizes.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "kernels/adi.hpp"

namespace {

template <class T>
void randomize(ff::vec_field<T>& u, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> d(-1, 1);
  for (auto& c : u.c)
    for (auto& v : c) v = T(d(rng));
}

template <class T>
double max_diff(const ff::vec_field<T>& a, const ff::vec_field<T>& b, double& scale) {
  double m = 0;
  scale = 0;
  for (int s = 0; s < 3; ++s)
    for (int k = 0; k < a.g.n; ++k)
      for (int j = 0; j < a.g.n; ++j)
        for (int i = 0; i < a.g.n; ++i) {
          const auto q = a.g.at(i, j, k);
          m = std::max(m, double(std::abs(a.c[s][q] - b.c[s][q])));
          scale = std::max(scale, double(std::abs(b.c[s][q])));
        }
  return m;
}

template <class T>
void check_sweeps(int n, bool padded) {
  const auto g = ff::make_shape<T>(n, padded);
  ff::vec_field<T> conv(g), u(g);
  randomize(conv, 1), randomize(u, 2);
  // nu and gamma as in the torus at 64^3 and far beyond (convection-dominated lines)
  for (const ff::adi_coeffs<T> cf :
       {ff::adi_coeffs<T>{T(0.12), T(0.008)}, ff::adi_coeffs<T>{T(2), T(0.9)}}) {
    // diagonally dominant: |a| + |c| <= 2 max(nu, gamma |w|) < b = 1 + 2 nu; the solve is
    // backward stable with condition number <= b / (b - |a| - |c|)
    const double b = 1 + 2 * double(cf.nu), off = 2 * std::max(double(cf.nu), double(cf.gamma));
    const double tol = 16 * n * std::numeric_limits<T>::epsilon() * b / (b - off);
    std::vector<T, ff::aligned_allocator<T>> scratch(ff::adi_scratch_size<T>(n));
    for (int axis = 0; axis < 3; ++axis) {
      ff::vec_field<T> a = u, r = u;
      ff::ref::adi_sweep(axis, cf, conv[axis], ff::view(r), scratch.data());
      ff::simd::adi_sweep(axis, cf, conv[axis], ff::view(a), scratch.data());
      double scale;
      const double d = max_diff(a, r, scale);
      EXPECT_LE(d, tol * scale) << "n " << n << " axis " << axis << " padded " << padded;
      // and the sweep changed something: this is not comparing a field with itself
      ff::vec_field<T> u0 = u;
      double s0;
      EXPECT_GT(max_diff(r, u0, s0), 1e-3);
    }
  }
}

TEST(Adi, SimdMatchesRefDouble) {
  for (int n : {8, 24, 40, 48, 64}) check_sweeps<double>(n, true);
  for (int n : {12, 24, 32}) check_sweeps<double>(n, false);
}

TEST(Adi, SimdMatchesRefFloat) {
  for (int n : {8, 24, 40, 64}) check_sweeps<float>(n, true);
  for (int n : {24, 32}) check_sweeps<float>(n, false);
}

// The sweeps honour their line range: planes (x, y) or rows (z) outside it are untouched.
TEST(Adi, SimdRangeTouchesOnlyItsLines) {
  const int n = 24;
  const auto g = ff::make_shape<double>(n);
  ff::vec_field<double> conv(g), u(g);
  randomize(conv, 3), randomize(u, 4);
  std::vector<double, ff::aligned_allocator<double>> scratch(ff::adi_scratch_size<double>(n));
  const ff::adi_coeffs<double> cf{0.3, 0.05};
  for (int axis = 0; axis < 3; ++axis) {
    ff::vec_field<double> a = u, r = u;
    ff::simd::adi_sweep(axis, cf, conv[axis], ff::view(a), scratch.data(), 5, 11);
    ff::ref::adi_sweep(axis, cf, conv[axis], ff::view(r), scratch.data(), 5, 11);
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const int o = axis == 2 ? j : k;
          const auto q = g.at(i, j, k);
          if (o < 5 || o >= 11)
            ASSERT_EQ(a.c[0][q], u.c[0][q]);
          else
            ASSERT_NEAR(a.c[0][q], r.c[0][q], 1e-13);
        }
  }
}

}  // namespace
