// The kernels of contractile, open and tethered fibers (issue 11): the open fiber's block solve
// against a dense solve, its forces against the closed fiber's, the contractile law's (58)-(61)
// and Jacobian at several activations (finite differences), tethers in Newton (the equation
// re-evaluated by the test, SIMD against ref), and the activation waveform's values.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "kernels/newton.hpp"
#include "solver/scene/scene.hpp"
#include "test_util.hpp"

namespace {

using namespace ff;
using test::ld;

mat3<double> random_mat(test::rng& g) {
  mat3<double> m;
  for (auto& row : m.a)
    for (double& v : row) v = test::uniform(g, -1, 1);
  return m;
}

// The open system -A_k Z_{k-1} + B_k Z_k - C_k Z_{k+1} = R_k (no A_0, no C_{np-1}) against
// Gaussian elimination in long double, blocks diagonally dominant.
TEST(OpenBlockTridiag, MatchesDenseSolve) {
  test::rng g(11);
  for (int np : {2, 3, 7, 40}) {
    std::vector<mat3<double>> A(np), B(np), C(np);
    std::vector<vec3<double>> R(np), Z(np);
    test::dense m(3 * np);
    std::vector<ld> b(3 * np);
    for (int k = 0; k < np; ++k) {
      A[k] = random_mat(g), B[k] = random_mat(g), C[k] = random_mat(g);
      for (int i = 0; i < 3; ++i) B[k].a[i][i] = 7 + test::uniform(g, 0, 1);
      R[k] = {test::uniform(g, -1, 1), test::uniform(g, -1, 1), test::uniform(g, -1, 1)};
      for (int i = 0; i < 3; ++i) {
        b[3 * k + i] = (&R[k].x)[i];
        for (int j = 0; j < 3; ++j) {
          m(3 * k + i, 3 * k + j) += B[k].a[i][j];
          if (k > 0) m(3 * k + i, 3 * (k - 1) + j) -= A[k].a[i][j];
          if (k + 1 < np) m(3 * k + i, 3 * (k + 1) + j) -= C[k].a[i][j];
        }
      }
    }
    A[0] = C[np - 1] = random_mat(g);  // never read
    ref::block_work<double> w;
    w.resize(np);
    ref::block_tridiag(np, A.data(), B.data(), C.data(), R.data(), Z.data(), w);
    const std::vector<ld> x = test::dense_solve(m, b);
    for (int k = 0; k < np; ++k)
      for (int i = 0; i < 3; ++i) EXPECT_NEAR((&Z[k].x)[i], double(x[3 * k + i]), 1e-13) << np;
  }
}

// An open fiber is the closed fiber without its closing link: the same force at every point but
// the two ends, whose force is their one link's; no force leaks out (sum_k f_k = 0).
TEST(OpenFiber, ForcesAwayFromTheEndsAreTheClosedFibers) {
  test::rng g(5);
  for (const auto& law : test::all_laws(3.0)) {
    const int np = 24;
    fiber_block<double> X = test::random_closed_fiber(np, g), fc(1, np), fo(1, np);
    const double ds = 0.9 * test::mean_link(X);
    ref::fiber_force(law, ds, X.cview(), fc.view());
    ref::fiber_force(law, ds, X.cview(), fo.view(), -1, true);
    for (int k = 1; k + 1 < np; ++k) EXPECT_EQ(test::get_point(fo, k).x, test::get_point(fc, k).x);
    const vec3<double> x0 = test::get_point(X, 0), x1 = test::get_point(X, 1);
    const vec3<double> end = (1 / ds) * ref::link_force(law, x1 - x0, ds);
    EXPECT_NEAR(test::get_point(fo, 0).y, end.y, 1e-12 * norm(end));
    vec3<double> sum{0, 0, 0};
    for (int k = 0; k < np; ++k) sum = sum + test::get_point(fo, k);
    EXPECT_LT(norm(sum), 1e-12 * norm(end) * np) << law_name(law.kind);
    fiber_block<double> fs(1, np);  // the lanes' version, bit for bit
    simd::fiber_force(law, ds, X.cview(), fs.view(), -1, true);
    for (int k = 0; k < np; ++k) EXPECT_EQ(test::get_point(fs, k).z, test::get_point(fo, k).z);
  }
}

// The contractile slack law t0 (1 - s a) plus a k_a t^2 keeps (58)-(61) at every activation, and
// its link Jacobian (67) matches central differences of the link force.
TEST(Contractile, LawKeepsAdmissibilityAndItsJacobianMatchesFiniteDifferences) {
  test::rng g(3);
  for (double a : {0.0, 0.25, 0.6, 1.0}) {
    tension_law<double> law{law_kind::slack, 40.0, 0.95 * (1 - 0.3 * a), 25.0 * a};
    EXPECT_EQ(law.sigma(0), 0.0);   // (58)
    EXPECT_EQ(law.dsigma(0), 0.0);  // (59)
    for (double t = 0; t < 2; t += 0.01) {
      EXPECT_GE(law.sigma(t), 0.0);   // (60)
      EXPECT_GE(law.dsigma(t), 0.0);  // (61)
      const double d = 1e-6;          // sigma' against a central difference
      EXPECT_NEAR(law.dsigma(t), (law.sigma(t + d) - law.sigma(t - d)) / (2 * d),
                  1e-5 * (1 + law.k));
    }
    const double ds = 0.01;
    for (int trial = 0; trial < 5; ++trial) {
      const vec3<double> r{test::uniform(g, -0.012, 0.012), test::uniform(g, -0.012, 0.012),
                           test::uniform(g, -0.012, 0.012)};
      const mat3<double> G = ref::link_jacobian(law, r, ds);
      for (int j = 0; j < 3; ++j) {
        vec3<double> rp = r, rm = r;
        const double h = 1e-7 * ds;
        (&rp.x)[j] += h, (&rm.x)[j] -= h;
        const vec3<double> fd =
            (1 / (2 * h)) * (ref::link_force(law, rp, ds) - ref::link_force(law, rm, ds));
        for (int i = 0; i < 3; ++i)
          EXPECT_NEAR(G.a[i][j], (&fd.x)[i], 1e-6 * (1 + std::abs(G.a[i][j]))) << a;
      }
      using V = simd::vec<double>;  // the lanes' law and Jacobian, bit for bit
      const vec3<V> rv{V(r.x), V(r.y), V(r.z)};
      EXPECT_EQ(simd::link_force(law, rv, ds).y.get(0), ref::link_force(law, r, ds).y);
      EXPECT_EQ(simd::link_jacobian(law, rv, ds).a[0][2].get(0), G.a[0][2]);
      for (int i = 0; i < 3; ++i)  // symmetric: Newton's system stays SPD
        for (int j = 0; j < 3; ++j) EXPECT_NEAR(G.a[i][j], G.a[j][i], 1e-12 * (1 + law.k));
    }
  }
}

// Newton with tethers on an open fiber: the converged X solves X = X0 + lam (f(X) - kappa (X -
// Y)) with f, the tether force and the residual summed by the test itself; SIMD lanes as ref.
TEST(Tethers, NewtonSolvesTheTetheredEquation) {
  test::rng g(8);
  const int np = 20, nf = 3;
  const tension_law<double> law{law_kind::slack, 30.0, 0.9, 0};
  fiber_block<double> X0(nf, np), Y(nf, np), fr(nf, np), fs(nf, np);
  aligned_vector<double> kappa(X0.x.size(), 0.0);
  const double ds = 0.01;
  for (int l = 0; l < X0.ld; ++l)  // padding lanes: copies of the last fiber, as the solver's
    for (int k = 0; k < np; ++k) {
      const int lr = std::min(l, nf - 1);
      if (l >= nf) {
        test::set_point(X0, k, test::get_point(X0, k, lr), l);
        test::set_point(Y, k, test::get_point(Y, k, lr), l);
        kappa[index_t(k) * X0.ld + l] = kappa[index_t(k) * X0.ld + lr];
        continue;
      }
      const vec3<double> p{0.3 + ds * k + test::uniform(g, -1e-3, 1e-3), 0.4 + 0.1 * lr,
                           0.5 + 0.02 * std::sin(0.3 * k + lr)};
      test::set_point(X0, k, p, l);
      test::set_point(Y, k, p + vec3<double>{0, 0, 0.01}, l);
      kappa[index_t(k) * X0.ld + l] = (k == 0 || k == np - 1 || k == 7) ? 500.0 + 100 * lr : 0.0;
    }
  newton_params<double> prm{2e-4, 1e-11, 30, 0, false};
  prm.open = true, prm.kappa = kappa.data(), prm.anchor = Y.cview();
  std::vector<ref::newton_work<double>> wr(1);
  wr[0].resize(np);
  simd::newton_work<double> ws;
  ws.resize(np);
  const int ir = ref::implicit_force(law, ds, prm, X0.cview(), fr.view(), wr[0]);
  const int is = simd::implicit_force(law, ds, prm, X0.cview(), fs.view(), ws);
  ASSERT_GT(ir, 0);
  EXPECT_EQ(ir, is);
  // The iterate X met |R(X)| <= tol; X* = X0 + lam f* = X + R(X), so the residual re-evaluated
  // at X* is at most |lam df/dX| tol, bounded (Gershgorin) by lam (4 max sigma' / ds^2 + kappa).
  double smax = 0;
  for (double t = 0; t < 1.5; t += 0.01) smax = std::max(smax, law.dsigma(t));
  const double bound = prm.lam * (4 * smax / (ds * ds) + 700.0) * prm.tol;
  for (int l = 0; l < nf; ++l) {
    // X* = X0 + lam f*; f* re-evaluated at X*: links (open ends) and tethers, by the test
    auto Xs = [&](int k) {
      return test::get_point(X0, k, l) + prm.lam * test::get_point(fr, k, l);
    };
    for (int k = 0; k < np; ++k) {
      vec3<double> f{0, 0, 0};
      if (k + 1 < np) f = f + (1 / ds) * ref::link_force(law, Xs(k + 1) - Xs(k), ds);
      if (k > 0) f = f + (1 / ds) * ref::link_force(law, Xs(k - 1) - Xs(k), ds);
      f = f - kappa[index_t(k) * X0.ld + l] * (Xs(k) - test::get_point(Y, k, l));
      const vec3<double> got = test::get_point(fr, k, l);
      EXPECT_LT(norm(f - got) * prm.lam, bound) << l << " " << k;  // a length, << ds
      EXPECT_NEAR(test::get_point(fs, k, l).x, got.x, 1e-12 * (1 + norm(got)));
    }
  }
}

// The beat: 0 at its start, 1/2 half way up, 1 at the end of the contraction, 1/2 half way down,
// 0 at rest; shifted by the phase and periodic. The table: linear between, held beyond.
TEST(Activation, WaveformAndTableValues) {
  activation_spec b;
  b.period = 1, b.contraction = 0.2, b.relaxation = 0.4, b.phase = 0.25;
  EXPECT_NEAR(b.value(0.25), 0, 1e-15);
  EXPECT_NEAR(b.value(0.35), 0.5, 1e-12);
  EXPECT_NEAR(b.value(0.45), 1, 1e-12);
  EXPECT_NEAR(b.value(0.65), 0.5, 1e-12);
  EXPECT_EQ(b.value(0.9), 0);
  EXPECT_EQ(b.value(0.1), 0);
  EXPECT_NEAR(b.value(3.35), 0.5, 1e-12);
  activation_spec t;
  t.t = {0.1, 0.3, 0.4}, t.a = {0.2, 1.0, 0.0};
  EXPECT_EQ(t.value(0), 0.2);
  EXPECT_NEAR(t.value(0.2), 0.6, 1e-12);
  EXPECT_NEAR(t.value(0.35), 0.5, 1e-12);
  EXPECT_EQ(t.value(5), 0.0);
}

}  // namespace
