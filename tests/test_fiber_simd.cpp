// Fiber forces and the lockstep Newton iteration with lanes over fibers: against ref::.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "kernels/newton.hpp"

namespace {

// nf closed fibers of np points, wavy circles of different stretches: fiber l stretched by
// 0.8 + 0.4 l / nf. With the slack law (t0 = 0.95) fiber 0 is slack everywhere (no force: it
// has converged before the first solve) while the stretched ones need several.
template <class T>
ff::fiber_block<T> wavy_group(int nf, int np, double ds, unsigned seed, double s0 = 0.8,
                              double s1 = 0.4) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> d(-0.2, 0.2);
  ff::fiber_block<T> X(nf, np);
  for (int l = 0; l < nf; ++l) {
    const double a = (s0 + s1 * l / nf) * np * ds / (2 * M_PI), ph = d(rng);
    for (int k = 0; k < np; ++k) {
      const double t = 2 * M_PI * k / np;
      const auto q = X.view().at(k, l);
      X.x[q] = T(0.5 + a * std::cos(t) * (1 + 0.04 * std::sin(3 * t + ph)));
      X.y[q] = T(0.5 + a * std::sin(t));
      X.z[q] = T(0.5 + 0.05 * a * std::cos(2 * t + ph) + 0.003 * d(rng));
    }
  }
  X.fill_padding();
  return X;
}

const ff::law_kind laws[] = {ff::law_kind::linear, ff::law_kind::quadratic, ff::law_kind::slack};

template <class T>
void check_force(int nf) {
  const int np = 40;
  const T ds = T(0.01), eps = std::numeric_limits<T>::epsilon();
  const auto X = wavy_group<T>(nf, np, ds, nf);
  for (auto kind : laws) {
    const ff::tension_law<T> law{kind, T(2), T(0.95)};
    ff::fiber_block<T> fr(nf, np), fs(nf, np);
    ff::ref::fiber_force(law, ds, X.cview(), fr.view());
    ff::simd::fiber_force(law, ds, X.cview(), fs.view());
    for (int k = 0; k < np; ++k)
      for (int l = 0; l < nf; ++l) {
        const auto q = fr.view().at(k, l);
        // each component is (g_+ - g_-)/ds with |g| <= sigma(t_max) <= 2 * 1.3^2: a few ulp of that
        const double tol = 8 * eps * 2 * 1.7 / ds;
        ASSERT_NEAR(fs.x[q], fr.x[q], tol) << "law " << int(kind) << " k " << k << " l " << l;
        ASSERT_NEAR(fs.y[q], fr.y[q], tol);
        ASSERT_NEAR(fs.z[q], fr.z[q], tol);
      }
  }
}

TEST(FiberSimd, ForceMatchesRef) {
  for (int nf : {1, 8, 13, 27}) check_force<double>(nf), check_force<float>(nf);
}

TEST(FiberSimd, LinkJacobianMatchesRef) {
  using V = ff::simd::vec<double>;
  constexpr int W = ff::simd::width<double>;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> d(-0.02, 0.02);
  for (auto kind : laws) {
    const ff::tension_law<double> law{kind, 3.0, 0.9};
    alignas(64) double rx[W], ry[W], rz[W];
    for (int l = 0; l < W; ++l) rx[l] = d(rng), ry[l] = d(rng), rz[l] = d(rng);
    rx[0] = ry[0] = rz[0] = 0;  // the zero link: G(0) = sigma'(0)/ds I
    const ff::vec3<V> r{xsimd::load_aligned(rx), xsimd::load_aligned(ry), xsimd::load_aligned(rz)};
    const auto Gs = ff::simd::link_jacobian(law, r, 0.01);
    for (int l = 0; l < W; ++l) {
      const auto Gr = ff::ref::link_jacobian(law, ff::vec3<double>{rx[l], ry[l], rz[l]}, 0.01);
      double scale = 0;
      for (auto& row : Gr.a)
        for (double v : row) scale = std::max(scale, std::abs(v));
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          alignas(64) double g[W];
          Gs.a[i][j].store_aligned(g);
          ASSERT_NEAR(g[l], Gr.a[i][j], 16 * 2.2e-16 * scale)
              << "law " << int(kind) << " lane " << l;
        }
    }
  }
}

// Lockstep Newton with masking against the per-fiber reference: the same f* and iteration counts.
template <class T>
void check_newton(int nf, double lam_scale) {
  const int np = 48;
  const T ds = T(0.01);
  const auto X0 = wavy_group<T>(nf, np, ds, 100 + nf);
  for (auto kind : laws) {
    const ff::tension_law<T> law{kind, T(1), T(0.95)};
    const ff::newton_params<T> prm{T(lam_scale * ds * ds), T(sizeof(T) == 8 ? 1e-13 : 1e-6), 30};
    ff::fiber_block<T> fr(nf, np), fs(nf, np);
    ff::ref::newton_work<T> wr;
    ff::simd::newton_work<T> ws;
    wr.resize(np), ws.resize(np);
    const int ir = ff::ref::implicit_force(law, ds, prm, X0.cview(), fr.view(), wr);
    const int is = ff::simd::implicit_force(law, ds, prm, X0.cview(), fs.view(), ws);
    ASSERT_GE(ir, 1);
    EXPECT_EQ(is, ir) << "law " << int(kind);
    // per fiber, the iteration counts differ: the masking matters
    std::vector<int> counts;
    for (int l = 0; l < nf; ++l)
      counts.push_back(ff::ref::newton_fiber(law, ds, prm, X0.cview(), fr.view(), l, wr));
    if (kind == ff::law_kind::slack) {
      EXPECT_EQ(*std::min_element(counts.begin(), counts.end()), 0);
    }
    double scale = 0;
    for (T v : fr.x) scale = std::max(scale, double(std::abs(v)));
    // both stop within tol of the same fixed point: f differs by <= 2 tol / lam (and round-off)
    const double tol =
        2 * double(prm.tol) / double(prm.lam) + 64 * std::numeric_limits<T>::epsilon() * scale;
    for (int k = 0; k < np; ++k)
      for (int l = 0; l < nf; ++l) {
        const auto q = fr.view().at(k, l);
        ASSERT_NEAR(fs.x[q], fr.x[q], tol) << "law " << int(kind) << " k " << k << " l " << l;
        ASSERT_NEAR(fs.y[q], fr.y[q], tol);
        ASSERT_NEAR(fs.z[q], fr.z[q], tol);
      }
  }
}

// Masking: fibers stretched 1.0 to 2.5 and wavy 0 to 30% converge after different numbers of
// iterations, all with non-zero forces, and with tol = 1e-6 a further step would still move a
// converged lane by ~1e-7. Each lane must end exactly where its own scalar Newton ends (the
// lanes run the same operations in the same order), not take the extra steps of its batch.
void check_masked_lanes(int fixed_point, double lam, bool warm = false);
TEST(FiberSimd, NewtonMaskedLanesMatchTheirOwnRun) { check_masked_lanes(0, 30); }
// With fixed-point first steps the lanes take different paths (some converge by fixed-point
// steps, some are put back and go on with Newton): each still ends where its own run ends.
TEST(FiberSimd, FixedPointLanesMatchTheirOwnRun) { check_masked_lanes(3, 1); }
// Warm starts (from a previous f*, different per lane) take the same per-lane paths.
TEST(FiberSimd, WarmStartLanesMatchTheirOwnRun) { check_masked_lanes(3, 1, true); }
void check_masked_lanes(int fixed_point, double lam, bool warm) {
  const int nf = 16, np = 48;
  const double ds = 0.01;
  ff::fiber_block<double> X0(nf, np);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> d(-0.2, 0.2);
  for (int l = 0; l < nf; ++l) {
    const double a = (1.0 + 1.5 * l / nf) * np * ds / (2 * M_PI), ph = d(rng), w = 0.3 * l / nf;
    for (int k = 0; k < np; ++k) {
      const double t = 2 * M_PI * k / np;
      const auto q = X0.view().at(k, l);
      X0.x[q] = 0.5 + a * std::cos(t) * (1 + w * std::sin(3 * t + ph));
      X0.y[q] = 0.5 + a * std::sin(t), X0.z[q] = 0.5 + w * a * std::cos(2 * t + ph);
    }
  }
  X0.fill_padding();
  for (auto kind : {ff::law_kind::quadratic, ff::law_kind::slack}) {
    const ff::tension_law<double> law{kind, 1.0, 0.95};
    const ff::newton_params<double> prm{lam * ds * ds, 1e-6, 30, fixed_point, warm};
    ff::fiber_block<double> fr(nf, np), fs(nf, np);
    for (size_t q = 0; warm && q < fr.x.size(); ++q)  // a guess of f*, different in each lane
      fr.x[q] = std::sin(0.7 * double(q)), fr.y[q] = std::cos(1.3 * double(q)), fr.z[q] = 0.1;
    fs = fr;
    ff::ref::newton_work<double> wr;
    ff::simd::newton_work<double> ws;
    wr.resize(np), ws.resize(np);
    std::vector<int> counts;
    int by_fixed_point = 0, by_newton = 0;  // fibers converged without / with a solve
    for (int l = 0; l < nf; ++l) {
      const long s0 = wr.solves;
      counts.push_back(ff::ref::newton_fiber(law, ds, prm, X0.cview(), fr.view(), l, wr));
      (wr.solves == s0 ? by_fixed_point : by_newton)++;
    }
    if (fixed_point > 0 && !warm) {  // both paths in one batch
      EXPECT_GT(by_fixed_point, 0) << int(kind);
      EXPECT_GT(by_newton, 0) << int(kind);
    }
    ASSERT_GE(ff::simd::implicit_force(law, ds, prm, X0.cview(), fs.view(), ws), 0);
    const auto [lo, hi] = std::minmax_element(counts.begin(), counts.end());
    ASSERT_GE(*lo, 1);
    ASSERT_GT(*hi, *lo) << "the lanes must converge at different iterations";
    double scale = 0;
    for (double v : fr.x) scale = std::max(scale, std::abs(v));
    for (int k = 0; k < np; ++k)
      for (int l = 0; l < nf; ++l) {
        const auto q = fr.view().at(k, l);
        ASSERT_NEAR(fs.x[q], fr.x[q], 4 * 2.2e-16 * scale) << "k " << k << " l " << l;
        ASSERT_NEAR(fs.y[q], fr.y[q], 4 * 2.2e-16 * scale) << "k " << k << " l " << l;
        ASSERT_NEAR(fs.z[q], fr.z[q], 4 * 2.2e-16 * scale) << "k " << k << " l " << l;
      }
  }
}

TEST(FiberSimd, NewtonMatchesRefDouble) {
  for (int nf : {5, 8, 13, 27}) check_newton<double>(nf, 1.0), check_newton<double>(nf, 100.0);
}

TEST(FiberSimd, NewtonMatchesRefFloat) {
  for (int nf : {5, 16, 27}) check_newton<float>(nf, 1.0);
}

}  // namespace
