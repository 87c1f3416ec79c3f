// The fluid step alone (49)-(53) against the Taylor-Green vortex, an exact Navier-Stokes solution.
#include <gtest/gtest.h>

#include <cmath>

#include "solver/ranks/ib_solver.hpp"

namespace {

// u_a = A sin(2 pi x_a) cos(2 pi x_b), u_b = -A cos(2 pi x_a) sin(2 pi x_b), decaying like
// exp(-2 nu (2 pi)^2 t), in the plane of axes (a, b).
double taylor_green_error(int n, int a, int b, double T) {
  ff::step_config cfg;
  cfg.n = n, cfg.dt = ff::scene::paper_dt(n), cfg.rho = 1, cfg.mu = 0.125;
  ff::ib_solver<double> s(cfg, {});
  const double h = 1.0 / n, A = 1, k = 2 * M_PI;
  auto field = [&](double t, int i, int j, int l, double& ua, double& ub) {
    const double x[3] = {i * h, j * h, l * h};
    const double d = A * std::exp(-2 * (cfg.mu / cfg.rho) * k * k * t);
    ua = d * std::sin(k * x[a]) * std::cos(k * x[b]);
    ub = -d * std::cos(k * x[a]) * std::sin(k * x[b]);
  };
  const auto& g = s.shape();
  for (int l = 0; l < n; ++l)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        field(0, i, j, l, s.velocity().c[a][g.at(i, j, l)], s.velocity().c[b][g.at(i, j, l)]);
  const int steps = int(std::lround(T / cfg.dt));
  for (int m = 0; m < steps; ++m) s.step();
  double err = 0;
  for (int l = 0; l < n; ++l)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        double ua, ub;
        field(steps * cfg.dt, i, j, l, ua, ub);
        const ff::index_t q = g.at(i, j, l);
        const int c = 3 - a - b;
        err = std::max({err, std::abs(s.velocity().c[a][q] - ua),
                        std::abs(s.velocity().c[b][q] - ub), std::abs(s.velocity().c[c][q])});
      }
  return err;
}

class TaylorGreen : public ::testing::TestWithParam<std::pair<int, int>> {};

TEST_P(TaylorGreen, ErrorFallsLikeHSquaredWithDtLikeHSquared) {
  const auto [a, b] = GetParam();
  const double T = 1.0 / 64;
  const double e16 = taylor_green_error(16, a, b, T), e32 = taylor_green_error(32, a, b, T),
               e64 = taylor_green_error(64, a, b, T);
  const double p1 = std::log2(e16 / e32), p2 = std::log2(e32 / e64);
  RecordProperty("order_16_32", std::to_string(p1));
  RecordProperty("order_32_64", std::to_string(p2));
  EXPECT_GE(p1, 1.9) << "errors " << e16 << " " << e32 << " " << e64;
  EXPECT_GE(p2, 1.9) << "errors " << e16 << " " << e32 << " " << e64;
  EXPECT_LT(e64, 1e-2);  // of an amplitude-1 vortex
}

INSTANTIATE_TEST_SUITE_P(Planes, TaylorGreen,
                         ::testing::Values(std::make_pair(0, 1), std::make_pair(1, 2),
                                           std::make_pair(2, 0)));

}  // namespace
