// The whole step: --kernels simd against --kernels ref on the torus, and the run's checksum.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

#include "solver/ranks/ib_solver.hpp"

namespace {

ff::step_config torus_config(int n, bool simd) {
  ff::step_config cfg;
  cfg.n = n, cfg.dt = ff::scene::paper_dt(n), cfg.beta = cfg.dt, cfg.simd = simd;
  return cfg;
}

std::vector<ff::group_init> torus(int n) {
  ff::torus_spec t;
  t.minor_radius = std::sqrt(2.0) * t.n * t.major_radius / t.m;
  return ff::build_torus(t, n);
}

// 20 steps of the torus at 32^3: velocity and fiber positions agree to 1e-10 relative (double),
// with the fixed-point Newton steps (the default) and with Newton's block solves every step.
class StepKernels : public ::testing::TestWithParam<int> {};
INSTANTIATE_TEST_SUITE_P(FixedPoint, StepKernels, ::testing::Values(3, 0));
TEST_P(StepKernels, SimdMatchesRefOnTheTorus) {
  const int n = 32;
  const auto init = torus(n);
  auto cr = torus_config(n, false), cs = torus_config(n, true);
  cr.newton_fixed_point = cs.newton_fixed_point = GetParam();
  ff::ib_solver<double> r(cr, init), s(cs, init);
  for (int i = 0; i < 20; ++i) {
    ASSERT_GE(r.step(), 0);
    ASSERT_GE(s.step(), 0);
  }
  double du = 0, umax = 0;
  for (int c = 0; c < 3; ++c)
    for (ff::index_t q = 0; q < r.shape().size(); ++q)
      du = std::max(du, std::abs(r.velocity().c[c][q] - s.velocity().c[c][q])),
      umax = std::max(umax, std::abs(r.velocity().c[c][q]));
  EXPECT_GT(umax, 0.1);  // the torus is moving
  EXPECT_LE(du, 1e-10 * umax);
  double dx = 0;
  const auto &rg = r.fibers(), &sg = s.fibers();
  for (size_t g = 0; g < rg.size(); ++g)
    for (const auto& pair :
         {std::make_pair(&rg[g].X.x, &sg[g].X.x), std::make_pair(&rg[g].X.y, &sg[g].X.y),
          std::make_pair(&rg[g].X.z, &sg[g].X.z)})
      for (size_t q = 0; q < pair.first->size(); ++q)
        dx = std::max(dx, std::abs((*pair.first)[q] - (*pair.second)[q]));
  EXPECT_LE(dx, 1e-10);  // positions are O(1)
}

// The whole step in float: the projection leaves D.u at float's round-off (relative to
// max|u| / h), as in double it leaves it at double's.
TEST(Step, FloatStepIsDivergenceFree) {
  const int n = 32;
  ff::ib_solver<float> f(torus_config(n, true), torus(n));
  for (int i = 0; i < 10; ++i) ASSERT_GE(f.step(), 0);
  double ke, umax;
  f.energy(ke, umax);
  ASSERT_GT(umax, 0.1);
  EXPECT_LT(f.max_divergence() * f.h() / umax, 64 * std::numeric_limits<float>::epsilon());
}

}  // namespace

// The threaded step is bitwise the thread count's: 20 torus steps at 32^3 on 1, 2 and 3
// threads leave the same velocity and fiber positions, bit for bit.
TEST(Step, BitwiseSameForOneTwoThreeThreads) {
  const int n = 32;
  const auto init = torus(n);
  std::vector<std::unique_ptr<ff::ib_solver<double>>> s;
  for (int nt = 1; nt <= 3; ++nt) {
    auto cfg = torus_config(n, true);
    cfg.threads = nt;
    s.push_back(std::make_unique<ff::ib_solver<double>>(cfg, init));
    for (int i = 0; i < 20; ++i) ASSERT_GE(s.back()->step(), 0);
  }
  for (int nt = 2; nt <= 3; ++nt) {
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(0, std::memcmp(s[0]->velocity().c[c], s[nt - 1]->velocity().c[c],
                               sizeof(double) * s[0]->shape().size()))
          << "threads " << nt;
    const auto &a = s[0]->fibers(), &b = s[nt - 1]->fibers();
    for (size_t g = 0; g < a.size(); ++g)
      for (const auto& pr :
           {std::make_pair(&a[g].X.x, &b[g].X.x), std::make_pair(&a[g].X.y, &b[g].X.y),
            std::make_pair(&a[g].X.z, &b[g].X.z)})
        EXPECT_EQ(
            0, std::memcmp(pr.first->data(), pr.second->data(), sizeof(double) * pr.first->size()))
            << "threads " << nt;
  }
}
