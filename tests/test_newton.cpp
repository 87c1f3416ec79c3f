// Newton for the implicit fiber force (44)-(47)/(55), X* = X0 + lam f(X*), with the block system
// (71)-(79). Truth: finite differences of the force, the fixed-point equation re-evaluated, and
// the scalar equation of a circle that stays a circle.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "kernels/newton.hpp"
#include "test_util.hpp"

namespace {

using namespace ff;
using test::ld;

const vec3<double> centre{0.5, 0.5, 0.5};

fiber_block<double> forces_of(const tension_law<double>& law, double ds,
                              const fiber_block<double>& X) {
  fiber_block<double> f(X.nf, X.np);
  ref::fiber_force(law, ds, X.cview(), f.view());
  return f;
}

void add_block(test::dense& m, int r, int c, double s, const mat3<double>& G) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(3 * r + i, 3 * c + j) += s * G.a[i][j];
}

// (75) with erratum 2: d f_k/d X_{k+-1} = G(X_{k+-1} - X_k)/ds, d f_k/d X_k = -(G+ + G-)/ds.
test::dense formula_jacobian(const tension_law<double>& law, double ds,
                             const fiber_block<double>& X) {
  const int np = X.np;
  test::dense m(3 * np);
  for (int k = 0; k < np; ++k) {
    const int kp = (k + 1) % np, km = (k + np - 1) % np;
    const vec3<double> x = test::get_point(X, k);
    const mat3<double> Gp = ref::link_jacobian(law, test::get_point(X, kp) - x, ds);
    const mat3<double> Gm = ref::link_jacobian(law, test::get_point(X, km) - x, ds);
    add_block(m, k, kp, 1 / ds, Gp);
    add_block(m, k, km, 1 / ds, Gm);
    add_block(m, k, k, -1 / ds, Gp + Gm);
  }
  return m;
}

// Central differences of fiber_force, step 1e-6 ds.
test::dense fd_jacobian(const tension_law<double>& law, double ds, const fiber_block<double>& X) {
  const int np = X.np;
  const double d = 1e-6 * ds;
  test::dense m(3 * np);
  for (int j = 0; j < 3 * np; ++j) {
    fiber_block<double> Xp = X, Xm = X;
    aligned_vector<double>* coord[3] = {&Xp.x, &Xp.y, &Xp.z};
    aligned_vector<double>* coordm[3] = {&Xm.x, &Xm.y, &Xm.z};
    (*coord[j % 3])[index_t(j / 3) * X.ld] += d;
    (*coordm[j % 3])[index_t(j / 3) * X.ld] -= d;
    const fiber_block<double> fp = forces_of(law, ds, Xp), fm = forces_of(law, ds, Xm);
    for (int k = 0; k < np; ++k) {
      const vec3<double> col = (1 / (2 * d)) * (test::get_point(fp, k) - test::get_point(fm, k));
      m(3 * k, j) = col.x, m(3 * k + 1, j) = col.y, m(3 * k + 2, j) = col.z;
    }
  }
  return m;
}

double max_entry(const test::dense& m) { return test::max_abs(m.a); }

TEST(Newton, ForceJacobianMatchesFiniteDifferences) {
  test::rng g(70);
  const fiber_block<double> X = test::random_closed_fiber(40, g);
  const double ds = test::mean_link(X);
  for (const auto& law : test::all_laws()) {
    const test::dense J = formula_jacobian(law, ds, X), Jfd = fd_jacobian(law, ds, X);
    const double size = max_entry(J);
    EXPECT_LT(test::max_diff(J.a, Jfd.a) / size, 1e-6) << int(law.kind);
    // symmetric and negative semidefinite: the Newton matrix I - lam J is SPD (62)-(70)
    for (int i = 0; i < J.n; ++i)
      for (int j = 0; j < i; ++j) EXPECT_NEAR(J(i, j), J(j, i), 1e-14 * size);
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<ld> x(J.n);
      ld xx = 0;
      for (auto& v : x) v = test::uniform(g, -1, 1), xx += v * v;
      const std::vector<ld> Jx = test::dense_matvec(J, x);
      ld q = 0;
      for (int i = 0; i < J.n; ++i) q += x[i] * Jx[i];
      EXPECT_LE(double(q), 1e-13 * size * double(xx)) << int(law.kind);
    }
  }
}

// The blocks Newton builds: A_k = -lam df_k/dX_{k-1}, C_k = -lam df_k/dX_{k+1},
// B_k = I - lam df_k/dX_k, the Jacobian of the residual X0 + lam f(X) - X up to sign.
TEST(Newton, NewtonMatricesAreTheResidualJacobian) {
  test::rng g(71);
  const fiber_block<double> X = test::random_closed_fiber(40, g);
  const double ds = test::mean_link(X), lam = 0.3 * ds * ds;
  for (const auto& law : test::all_laws()) {
    const test::dense Jfd = fd_jacobian(law, ds, X);
    ref::newton_work<double> w;
    w.resize(X.np);
    for (int k = 0; k < X.np; ++k) {
      const vec3<double> p = test::get_point(X, k);
      w.x[k] = p.x, w.y[k] = p.y, w.z[k] = p.z;
    }
    ref::newton_matrices(law, ds, lam, w);
    const double tol = 1e-6 * lam * max_entry(Jfd);
    for (int k = 0; k < X.np; ++k) {
      const int kp = (k + 1) % X.np, km = (k + X.np - 1) % X.np;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          EXPECT_NEAR(w.blocks(k).A.a[i][j], lam * Jfd(3 * k + i, 3 * km + j), tol);
          EXPECT_NEAR(w.blocks(k).C.a[i][j], lam * Jfd(3 * k + i, 3 * kp + j), tol);
          EXPECT_NEAR(w.blocks(k).B.a[i][j], (i == j) - lam * Jfd(3 * k + i, 3 * k + j), tol);
        }
    }
  }
}

fiber_block<double> perturbed_circle(int np, double a) {
  fiber_block<double> X(1, np);
  for (int k = 0; k < np; ++k) {
    const double th = 2 * M_PI * k / np, r = a * (1 + 0.05 * std::cos(3 * th));
    test::set_point(
        X, k,
        centre + vec3<double>{r * std::cos(th), r * std::sin(th), 0.01 * a * std::sin(2 * th)});
  }
  X.fill_padding();
  return X;
}

// lam * sigma'(1) / ds^2 = stiff: the dimensionless stiffness of the implicit step.
double lam_for(const tension_law<double>& law, double ds, double stiff) {
  return stiff * ds * ds / law.dsigma(1.0);
}

int run_newton(const tension_law<double>& law, double ds, double lam, double tol, int max_iter,
               const fiber_block<double>& X0, fiber_block<double>& f) {
  ref::newton_work<double> w;
  w.resize(X0.np);
  return ref::implicit_force(law, ds, newton_params<double>{lam, tol, max_iter}, X0.cview(),
                             f.view(), w);
}

fiber_block<double> step_of(const fiber_block<double>& X0, double lam,
                            const fiber_block<double>& f) {
  fiber_block<double> X = X0;
  for (int l = 0; l < X0.nf; ++l)
    for (int k = 0; k < X0.np; ++k)
      test::set_point(X, k, test::get_point(X0, k, l) + lam * test::get_point(f, k, l), l);
  return X;
}

TEST(Newton, ConvergesInFewIterations) {
  const int np = 40;
  const double a = 0.1, ds = 2 * M_PI * a / np, tol = 1e-12;
  const fiber_block<double> X0 = perturbed_circle(np, a);
  for (const auto& law : test::all_laws())
    for (double stiff : {1.0, 100.0}) {
      fiber_block<double> f(1, np);
      const int it = run_newton(law, ds, lam_for(law, ds, stiff), tol, 50, X0, f);
      EXPECT_GE(it, 1) << int(law.kind) << " stiff " << stiff;
      EXPECT_LE(it, 6) << int(law.kind) << " stiff " << stiff;
      if (law.kind == law_kind::linear) {
        EXPECT_EQ(it, 1);
      }  // f is linear in X: one exact step
    }
}

// X~ = X0 + lam f*: re-evaluating f there must return f* up to what the tolerance allows:
// X~ = X* + R with |R| <= tol, and f is Lipschitz with constant 4 max|G| / ds (max norm).
TEST(Newton, ResultSatisfiesTheFixedPointEquation) {
  const int np = 40;
  const double a = 0.1, ds = 2 * M_PI * a / np, tol = 1e-12;
  const fiber_block<double> X0 = perturbed_circle(np, a);
  for (const auto& law : test::all_laws())
    for (double stiff : {1.0, 100.0}) {
      const double lam = lam_for(law, ds, stiff);
      fiber_block<double> f(1, np);
      ASSERT_GT(run_newton(law, ds, lam, tol, 50, X0, f), 0);
      const fiber_block<double> X = step_of(X0, lam, f), f2 = forces_of(law, ds, X);
      double gmax = 0, err = 0, fmax = 0;
      for (int k = 0; k < np; ++k) {
        const double len = norm(test::get_point(X, (k + 1) % np) - test::get_point(X, k));
        const double across = double(test::sigma_of(law, len / ds) / len);
        gmax = std::max({gmax, across, double(test::dsigma_of(law, len / ds) / ds)});
        err = std::max(err, lam * norm(test::get_point(f2, k) - test::get_point(f, k)));
        fmax = std::max(fmax, lam * norm(test::get_point(f, k)));
      }
      EXPECT_LT(err, 2 * (1 + lam * 4 * gmax / ds) * tol + 1e-14 * fmax)
          << int(law.kind) << " stiff " << stiff;
      if (stiff == 1.0) {
        EXPECT_LT(err / fmax, 1e-9);
      }
    }
}

// Fixed-point first steps (newton_params::fixed_point): where lam G is small they converge
// with no block solve at all; where it is not (stiff 100: the step does not cut the residual
// 10x) the fiber is put back and Newton takes over. Either way the same fixed point as Newton
// alone, within what the tolerance allows.
TEST(Newton, FixedPointStepsReachTheSameSolution) {
  const int np = 40;
  const double a = 0.1, ds = 2 * M_PI * a / np, tol = 1e-12;
  const fiber_block<double> X0 = perturbed_circle(np, a);
  for (const auto& law : test::all_laws())
    for (double stiff : {1e-3, 100.0}) {
      const double lam = lam_for(law, ds, stiff);
      fiber_block<double> fn(1, np), ff(1, np);
      ref::newton_work<double> wn, wf;
      wn.resize(np), wf.resize(np);
      const int in = ref::implicit_force(law, ds, newton_params<double>{lam, tol, 50, 0},
                                         X0.cview(), fn.view(), wn);
      const int iff = ref::implicit_force(law, ds, newton_params<double>{lam, tol, 50, 3},
                                          X0.cview(), ff.view(), wf);
      ASSERT_GT(in, 0);
      ASSERT_GT(iff, 0);
      if (stiff < 1) {
        EXPECT_EQ(wf.solves, 0) << int(law.kind);  // fixed-point steps alone
      } else {
        EXPECT_GT(wf.solves, 0) << int(law.kind);  // rejected: Newton did it
      }
      double fmax = 0, err = 0;
      for (int k = 0; k < np; ++k) {
        fmax = std::max(fmax, norm(test::get_point(fn, k)));
        err = std::max(err, norm(test::get_point(ff, k) - test::get_point(fn, k)));
      }
      // both within tol of X*: lam f differs by at most 2 tol (plus round-off)
      EXPECT_LE(lam * err, 2 * tol + 1e-14 * lam * fmax) << int(law.kind) << " stiff " << stiff;
    }
}

// The fixed-point steps do not use up Newton's budget: with max_iter = 1 a linear fiber whose
// fixed-point step is refused still gets its one exact Newton step. A fiber with a NaN point
// never counts as converged: it fails.
TEST(Newton, FixedPointBudgetAndNaN) {
  const int np = 40;
  const double a = 0.1, ds = 2 * M_PI * a / np, tol = 1e-12;
  fiber_block<double> X0 = perturbed_circle(np, a);
  const tension_law<double> lin{law_kind::linear, 1.0, 0.0};
  const double lam = lam_for(lin, ds, 100.0);
  fiber_block<double> f(1, np);
  ref::newton_work<double> w;
  w.resize(np);
  EXPECT_GT(
      ref::implicit_force(lin, ds, newton_params<double>{lam, tol, 1, 3}, X0.cview(), f.view(), w),
      0);
  EXPECT_EQ(w.solves, 1);
  X0.x[X0.view().at(7, 0)] = std::nan("");
  X0.fill_padding();
  simd::newton_work<double> ws;
  ws.resize(np);
  for (int fp : {0, 3}) {
    const newton_params<double> prm{lam, tol, 5, fp};
    EXPECT_EQ(ref::implicit_force(lin, ds, prm, X0.cview(), f.view(), w), -1) << fp;
    EXPECT_EQ(simd::implicit_force(lin, ds, prm, X0.cview(), f.view(), ws), -1) << fp;
  }
}

// A warm start from the last step's f* (newton_params::warm): on the same X0 it needs at most
// a step; on a nearby X0 it reaches the cold start's solution in no more iterations.
TEST(Newton, WarmStartFromTheLastForce) {
  const int np = 40;
  const double a = 0.1, ds = 2 * M_PI * a / np, tol = 1e-12;
  const fiber_block<double> X0 = perturbed_circle(np, a);
  fiber_block<double> X1 = X0;
  for (size_t q = 0; q < X1.x.size(); ++q) X1.x[q] += 1e-5 * std::sin(3.0 * double(q));
  for (const auto& law : test::all_laws())
    for (double stiff : {1.0, 100.0})
      for (int fp : {0, 3}) {
        const double lam = lam_for(law, ds, stiff);
        ref::newton_work<double> w;
        w.resize(np);
        fiber_block<double> f(1, np), cold(1, np);
        const newton_params<double> c{lam, tol, 50, fp, false}, h{lam, tol, 50, fp, true};
        ASSERT_GT(ref::implicit_force(law, ds, c, X0.cview(), f.view(), w), 0);
        // from its own f*: the guess is X* up to the tolerance, so at most one more step (two
        // when that step is a fixed-point step refused at round-off level)
        EXPECT_LE(ref::implicit_force(law, ds, h, X0.cview(), f.view(), w), fp > 0 ? 2 : 1);
        const int ic = ref::implicit_force(law, ds, c, X1.cview(), cold.view(), w);
        const int iw = ref::implicit_force(law, ds, h, X1.cview(), f.view(), w);
        ASSERT_GT(ic, 0);
        EXPECT_LE(iw, ic) << int(law.kind) << " stiff " << stiff;
        double err = 0, fmax = 0;
        for (int k = 0; k < np; ++k) {
          fmax = std::max(fmax, norm(test::get_point(cold, k)));
          err = std::max(err, norm(test::get_point(f, k) - test::get_point(cold, k)));
        }
        EXPECT_LE(lam * err, 2 * tol + 1e-14 * lam * fmax) << int(law.kind) << " stiff " << stiff;
      }
}

// An exact circle of radius a stays a circle: r* solves r = a - lam 2 sigma(2 r s/ds) s/ds,
// s = sin(pi/np) (bisection in long double). Since I - lam J is SPD with eigenvalues >= 1, the
// Newton error is at most |R|_2 <= sqrt(3 np) tol.
ld circle_radius(const tension_law<double>& law, double ds, double lam, double a, int np) {
  const ld s = std::sin(M_PI / np);
  ld lo = 0, hi = a;
  for (int i = 0; i < 200; ++i) {
    const ld r = (lo + hi) / 2;
    (r - a + lam * 2 * test::sigma_of(law, 2 * r * s / ds) * s / ds > 0 ? hi : lo) = r;
  }
  return (lo + hi) / 2;
}

TEST(Newton, CircleMatchesScalarEquation) {
  const int np = 40, nf = 3;
  const double radii[nf] = {0.08, 0.1, 0.12}, ds = 2 * M_PI * 0.1 / np, tol = 1e-12;
  for (const auto& law : test::all_laws())
    for (double stiff : {1.0, 100.0}) {
      const double lam = lam_for(law, ds, stiff);
      fiber_block<double> X0(nf, np), f(nf, np);
      for (int l = 0; l < nf; ++l)
        for (int k = 0; k < np; ++k)
          test::set_point(X0, k, test::circle_point(centre, radii[l], k, np), l);
      X0.fill_padding();
      std::fill(f.x.begin(), f.x.end(), NAN);
      ASSERT_GT(run_newton(law, ds, lam, tol, 50, X0, f), 0);
      const fiber_block<double> X = step_of(X0, lam, f);
      for (int l = 0; l < nf; ++l) {
        const double r = double(circle_radius(law, ds, lam, radii[l], np));
        for (int k = 0; k < np; ++k)
          EXPECT_LT(norm(test::get_point(X, k, l) - test::circle_point(centre, r, k, np)),
                    2 * (1 + std::sqrt(3.0 * np)) * tol + 1e-15)
              << int(law.kind) << " stiff " << stiff << " fiber " << l;
      }
      for (int k = 0; k < np; ++k)  // padding lanes are not written
        for (int pad = nf; pad < f.ld; ++pad) EXPECT_TRUE(std::isnan(f.x[index_t(k) * f.ld + pad]));
    }
}

// lam = 0: X* = X0, no solve, f = f(X0), here the regular-polygon closed form.
TEST(Newton, ZeroLambdaReturnsExplicitForce) {
  const int np = 40;
  const double a = 0.1, ds = 2 * M_PI * a / np;
  fiber_block<double> X0(1, np), f(1, np);
  for (int k = 0; k < np; ++k) test::set_point(X0, k, test::circle_point(centre, a, k, np));
  for (const auto& law : test::all_laws()) {
    EXPECT_EQ(run_newton(law, ds, 0.0, 1e-12, 10, X0, f), 0);
    const double s = std::sin(M_PI / np);
    const double mag = double(2 * test::sigma_of(law, 2 * a * s / ds) * s / ds);
    const double tol =
        test::polygon_tolerance(law, 2 * a * s / ds, 2 * a * s, norm(centre) + a, np);
    for (int k = 0; k < np; ++k) {
      const vec3<double> want = (-mag / a) * (test::get_point(X0, k) - centre);
      EXPECT_LE(norm(test::get_point(f, k) - want), tol * mag);
    }
  }
}

TEST(Newton, ReportsFailureWhenOutOfIterations) {
  const int np = 40;
  const double a = 0.1, ds = 2 * M_PI * a / np;
  const fiber_block<double> X0 = perturbed_circle(np, a);
  const tension_law<double> law{law_kind::quadratic, 2.0, 0};
  fiber_block<double> f(1, np);
  EXPECT_EQ(run_newton(law, ds, lam_for(law, ds, 100), 1e-12, 1, X0, f), -1);
  EXPECT_EQ(run_newton(law, ds, lam_for(law, ds, 1), 1e-12, 0, X0, f), -1);
  EXPECT_GT(run_newton(law, ds, lam_for(law, ds, 100), 1e-12, 50, X0, f), 1);  // solvable
}

}  // namespace
