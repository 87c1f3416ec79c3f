// Measurements of a run against synthetic signals whose answers are known.
#include <gtest/gtest.h>

#include <cmath>

#include "solver/output/summary.hpp"

namespace {

std::vector<double> times(int n, double dt) {
  std::vector<double> t(n);
  for (int i = 0; i < n; ++i) t[i] = i * dt;
  return t;
}

TEST(Period, RecoversADampedCosineOnADriftingBaseline) {
  for (double T : {0.0625, 0.05, 0.08}) {
    const auto t = times(369, 1.0 / 4096);
    std::vector<double> a(t.size());
    for (size_t i = 0; i < t.size(); ++i)  // start-up wiggle, drift, damped swing
      a[i] = -0.002 + 0.01 * t[i] + 0.004 * std::exp(-12 * t[i]) * std::cos(2 * M_PI * t[i] / T) +
             0.0003 * std::exp(-t[i] / 0.002) * std::sin(2 * M_PI * t[i] / 0.003);
    const auto p = ff::estimate_period(t, a);
    ASSERT_TRUE(p.has_value()) << T;
    EXPECT_NEAR(*p, T, 0.01 * T);
  }
}

TEST(Period, NullWithoutAVibration) {
  const auto t = times(200, 1e-3);
  std::vector<double> a(t.size());
  for (size_t i = 0; i < t.size(); ++i) a[i] = std::exp(-t[i] / 0.05);  // monotone decay
  EXPECT_FALSE(ff::estimate_period(t, a).has_value());
}

TEST(Checksum, IsFnv1aAndSeesEveryBit) {
  ff::checksum c;
  c.add("a", 1);
  EXPECT_EQ(c.hex(), "af63dc4c8601ec8c");  // FNV-1a 64 of "a" (published test vector)
  double x = 1.0, y = std::nextafter(1.0, 2.0);
  ff::checksum cx, cy;
  cx.add(&x, sizeof x), cy.add(&y, sizeof y);
  EXPECT_NE(cx.hex(), cy.hex());
}

TEST(Median, OddAndEven) {
  EXPECT_EQ(ff::median({3, 1, 2}), 2);
  EXPECT_EQ(ff::median({4, 1, 3, 2}), 2.5);
}

}  // namespace
