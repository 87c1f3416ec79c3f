// An open fiber's bending force (kernels/bending.hpp) against its energy's finite differences
// and a circular arc; the SIMD kernel against ref::; the block-pentadiagonal solve against a
// dense one; Newton and the implicit coupling's kernels with bending against the equations
// they solve.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "kernels/fiber_jacobian.hpp"
#include "test_util.hpp"

namespace {

using namespace ff;

// The energy per unit spacing, summed here from its definition: kappa / 2 sum |D2 X|^2 / ds^3.
double energy_of(const fiber_block<double>& X, int l, double kappa, double ds) {
  double e = 0;
  for (int m = 1; m + 1 < X.np; ++m) {
    const vec3<double> d = test::get_point(X, m + 1, l) - 2.0 * test::get_point(X, m, l) +
                           test::get_point(X, m - 1, l);
    e += dot(d, d);
  }
  return kappa / 2 * e / (ds * ds * ds);
}

fiber_block<double> wavy_open(int nf, int np, double ds, test::rng& g) {
  fiber_block<double> X(nf, np);
  for (int l = 0; l < nf; ++l)
    for (int k = 0; k < np; ++k)
      test::set_point(
          X, k,
          {0.3 + k * ds, 0.5 + 0.3 * ds * std::sin(0.7 * k + l) + test::uniform(g, -1, 1) * 1e-3,
           0.5 + 0.01 * l + test::uniform(g, -1, 1) * 1e-3},
          l);
  X.fill_padding();
  return X;
}

TEST(Bending, TheForceIsMinusTheEnergysGradient) {
  test::rng g(7);
  const double ds = 0.01, kappa = 0.3;
  for (int np : {3, 4, 5, 12}) {
    fiber_block<double> X = wavy_open(1, np, ds, g), f(1, np);
    ref::bending_force(kappa, ds, X.cview(), f.view());
    EXPECT_NEAR(ref::bending_energy<double>(kappa, ds, 1.0, X.cview(), 0),
                energy_of(X, 0, kappa, ds), 1e-12 * energy_of(X, 0, kappa, ds));
    for (int k = 0; k < np; ++k)
      for (double* c : {X.x.data(), X.y.data(), X.z.data()}) {
        const auto q = X.view().at(k, 0);
        const double x = c[q], eps = 1e-6 * ds;
        c[q] = x + eps;
        const double ep = energy_of(X, 0, kappa, ds);
        c[q] = x - eps;
        const double em = energy_of(X, 0, kappa, ds);
        c[q] = x;
        const double fd = -(ep - em) / (2 * eps) / ds;  // f = -(1 / ds) dE/dX_k (per dq ds)
        const double* fc = c == X.x.data() ? f.x.data() : c == X.y.data() ? f.y.data() : f.z.data();
        EXPECT_NEAR(fc[q], fd, 1e-6 * kappa / (ds * ds * ds * ds) * ds)
            << "np " << np << " k " << k;
      }
  }
}

// A circular arc of radius r: E = kappa L / (2 r^2), L the length of the np - 2 interior points
// (the second differences; the free ends hold none), and inside, f = -kappa X_ssss = -kappa / r^3
// along the outward normal, both to O(ds^2); the tangential part is round-off, a few ulp of the
// points times kappa / ds^4.
TEST(Bending, AnArcHasTheElasticaEnergyAndForce) {
  const double r = 0.2, kappa = 0.05;
  const int np = 81;
  const double th = 2.0, dth = th / (np - 1), ds = 2 * r * std::sin(dth / 2);
  fiber_block<double> X(1, np), f(1, np);
  for (int k = 0; k < np; ++k)
    test::set_point(X, k, {0.5 + r * std::cos(k * dth), 0.5 + r * std::sin(k * dth), 0.5});
  ref::bending_force(kappa, ds, X.cview(), f.view());
  const double L = (np - 2) * ds, ulp = 64 * 2.2e-16 * kappa / std::pow(ds, 4);
  EXPECT_NEAR(ref::bending_energy<double>(kappa, ds, 1.0, X.cview(), 0), kappa * L / (2 * r * r),
              1e-3 * kappa * L / (2 * r * r));
  for (int k = 2; k + 2 < np; ++k) {
    const vec3<double> n{std::cos(k * dth), std::sin(k * dth), 0}, fk = test::get_point(f, k);
    EXPECT_NEAR(dot(fk, n), -kappa / (r * r * r), 2e-3 * kappa / (r * r * r)) << k;
    EXPECT_NEAR(norm(fk - dot(fk, n) * n), 0, ulp) << k;
  }
}

template <class T>
void check_simd(int nf) {
  test::rng g(nf);
  const int np = 17;
  fiber_block<T> X(nf, np), fr(nf, np), fs(nf, np);
  for (auto* v : {&X.x, &X.y, &X.z})
    for (auto& c : *v) c = T(test::uniform(g, 0, 1));
  for (size_t q = 0; q < fr.x.size(); ++q) fr.x[q] = fs.x[q] = T(q % 7);  // it adds to f
  X.fill_padding();
  ref::bending_force(T(0.02), T(0.01), X.cview(), fr.view());
  simd::bending_force(T(0.02), T(0.01), X.cview(), fs.view());
  for (int k = 0; k < np; ++k)
    for (int l = 0; l < nf; ++l) {
      const auto q = fr.view().at(k, l);
      ASSERT_EQ(std::memcmp(&fr.x[q], &fs.x[q], sizeof(T)), 0) << k << " " << l;
      ASSERT_EQ(std::memcmp(&fr.y[q], &fs.y[q], sizeof(T)), 0) << k << " " << l;
      ASSERT_EQ(std::memcmp(&fr.z[q], &fs.z[q], sizeof(T)), 0) << k << " " << l;
    }
}

TEST(Bending, SimdIsRefBitForBit) {
  for (int nf : {1, 8, 13, 27}) check_simd<double>(nf), check_simd<float>(nf);
}

TEST(Bending, ThePentadiagonalSolveIsTheDenseOne) {
  test::rng g(3);
  for (int np : {1, 2, 3, 4, 9}) {
    std::vector<ref::blocks5<double>> rows(np);
    test::dense m(3 * np);
    for (int k = 0; k < np; ++k) {
      mat3<double>* b[5] = {&rows[k].E, &rows[k].A, &rows[k].B, &rows[k].C, &rows[k].D};
      for (int j = 0; j < 5; ++j)
        for (int i = 0; i < 3; ++i)
          for (int c = 0; c < 3; ++c) {
            double v = test::uniform(g, -1, 1) + (j == 2 && i == c ? 16.0 : 0.0);
            b[j]->a[i][c] = v;
            if (k + j - 2 >= 0 && k + j - 2 < np) m(3 * k + i, 3 * (k + j - 2) + c) = v;
          }
    }
    std::vector<vec3<double>> R(np), Z(np);
    std::vector<test::ld> rhs(3 * np);
    for (int k = 0; k < np; ++k) {
      R[k] = {test::uniform(g, -1, 1), test::uniform(g, -1, 1), test::uniform(g, -1, 1)};
      rhs[3 * k] = R[k].x, rhs[3 * k + 1] = R[k].y, rhs[3 * k + 2] = R[k].z;
    }
    ref::block_work<double> w;
    w.resize(np);
    ref::block_pentadiag(
        np, [&](int k) { return rows[k]; }, R.data(), Z.data(), w);
    const std::vector<test::ld> z = test::dense_solve(m, rhs);
    for (int k = 0; k < np; ++k) {
      EXPECT_NEAR(Z[k].x, double(z[3 * k]), 1e-13) << np << " " << k;
      EXPECT_NEAR(Z[k].y, double(z[3 * k + 1]), 1e-13);
      EXPECT_NEAR(Z[k].z, double(z[3 * k + 2]), 1e-13);
    }
  }
}

// An open fiber of np points under tension and stiff bending (lam kappa / ds^4 = 40: the
// bending's part of |lam J| is 640), nf copies with shifted phases.
struct stiff_case {
  int nf, np = 24;
  double ds = 0.01, kappa = 0.02;
  tension_law<double> law{law_kind::linear, 2.0, 0.0};
  fiber_block<double> X0;
  newton_params<double> prm;
  explicit stiff_case(int n, double lam_c = 40) : nf(n) {  // lam_c: lam kappa / ds^4
    test::rng g(11);
    X0 = wavy_open(nf, np, ds, g);
    prm.lam = lam_c * std::pow(ds, 4) / kappa;
    prm.tol = 1e-12, prm.max_iter = 30, prm.open = true, prm.bending = kappa;
  }
  fiber_block<double> force(const fiber_block<double>& X) const {  // F(X), tension and bending
    fiber_block<double> f(X.nf, X.np);
    ref::fiber_force(law, ds, X.cview(), f.view(), -1, true);
    ref::bending_force(kappa, ds, X.cview(), f.view());
    return f;
  }
};

TEST(Bending, NewtonSolvesTheImplicitEquationInAFewIterations) {
  stiff_case c(8);
  fiber_block<double> fr(c.nf, c.np), fs(c.nf, c.np), Xs = c.X0;
  ref::newton_work<double> wr;
  simd::newton_work<double> ws;
  wr.resize(c.np), ws.resize(c.np);
  for (int l = 0; l < c.nf; ++l) {
    const int it = ref::newton_fiber(c.law, c.ds, c.prm, c.X0.cview(), fr.view(), l, wr);
    EXPECT_GE(it, 1);
    EXPECT_LE(it, 6) << "fiber " << l;  // quadratic convergence: the Jacobian is the force's
  }
  EXPECT_GE(simd::newton_lanes(c.law, c.ds, c.prm, c.X0.cview(), fs.view(), 0, ws), 1);
  for (std::size_t q = 0; q < Xs.x.size(); ++q)  // X* = X0 + lam f*
    Xs.x[q] += c.prm.lam * fr.x[q], Xs.y[q] += c.prm.lam * fr.y[q], Xs.z[q] += c.prm.lam * fr.z[q];
  const fiber_block<double> F = c.force(Xs);
  const double scale = c.kappa / std::pow(c.ds, 4) * c.ds;  // a force density of h-sized bends
  // X* - X = R (|R| <= tol), so lam (F(X*) - f*) = lam J R: |lam J| <= lam (16 kappa / ds^4 +
  // 4 k / ds^2), the bending's and the linear law's largest eigenvalues.
  const double bound =
      c.prm.lam * (16 * c.kappa / std::pow(c.ds, 4) + 4 * 2.0 / (c.ds * c.ds)) * c.prm.tol;
  for (int l = 0; l < c.nf; ++l)
    for (int k = 0; k < c.np; ++k) {
      const auto q = F.view().at(k, l);
      EXPECT_NEAR(c.prm.lam * (F.x[q] - fr.x[q]), 0, bound) << l << " " << k;
      EXPECT_NEAR(c.prm.lam * (F.y[q] - fr.y[q]), 0, bound);
      EXPECT_NEAR(c.prm.lam * (F.z[q] - fr.z[q]), 0, bound);
      EXPECT_NEAR(fs.x[q], fr.x[q], 1e-9 * scale);
      EXPECT_NEAR(fs.y[q], fr.y[q], 1e-9 * scale);
      EXPECT_NEAR(fs.z[q], fr.z[q], 1e-9 * scale);
    }
}

// The implicit coupling's K z with bending is the derivative of F (central differences), in
// ref:: and on lanes; its preconditioner's Z solves (I - lam K) Z = R, in ref:: and on lanes.
TEST(Bending, TheCouplingsJacobianIsTheForcesDerivative) {
  stiff_case c(8);
  test::rng g(5);
  fiber_block<double> z(c.nf, c.np), R(c.nf, c.np), Kr(c.nf, c.np), Ks(c.nf, c.np), Z(c.nf, c.np),
      Zs(c.nf, c.np);
  for (auto* b : {&z, &R})
    for (auto* v : {&b->x, &b->y, &b->z})
      for (auto& x : *v) x = test::uniform(g, -1, 1) * c.ds;
  const double eps = 1e-5;
  fiber_block<double> Xp = c.X0, Xm = c.X0;
  for (std::size_t q = 0; q < z.x.size(); ++q)
    Xp.x[q] += eps * z.x[q], Xp.y[q] += eps * z.y[q], Xp.z[q] += eps * z.z[q],
        Xm.x[q] -= eps * z.x[q], Xm.y[q] -= eps * z.y[q], Xm.z[q] -= eps * z.z[q];
  const fiber_block<double> Fp = c.force(Xp), Fm = c.force(Xm);
  simd::fiber_jacobian(c.law, c.ds, c.prm, c.X0.cview(), z.cview(), Ks.view(), 0);
  simd::newton_work<double> ws;
  ws.resize(c.np);
  simd::coupling_precondition(c.law, c.ds, c.prm, c.X0.cview(), R.cview(), Zs.view(), 0, ws);
  ref::newton_work<double> w;
  w.resize(c.np);
  for (int l = 0; l < c.nf; ++l) {
    ref::fiber_jacobian(c.law, c.ds, c.prm, c.X0.cview(), z.cview(), Kr.view(), l);
    ref::coupling_precondition(c.law, c.ds, c.prm, c.X0.cview(), R.cview(), Z.view(), l, w);
  }
  fiber_block<double> KZ(c.nf, c.np);
  for (int l = 0; l < c.nf; ++l)
    ref::fiber_jacobian(c.law, c.ds, c.prm, c.X0.cview(), Z.cview(), KZ.view(), l);
  const double scale = c.kappa / std::pow(c.ds, 4);
  for (int l = 0; l < c.nf; ++l)
    for (int k = 0; k < c.np; ++k) {
      const auto q = z.view().at(k, l);
      EXPECT_NEAR(Kr.x[q], (Fp.x[q] - Fm.x[q]) / (2 * eps), 1e-6 * scale * c.ds) << l << " " << k;
      EXPECT_NEAR(Kr.y[q], (Fp.y[q] - Fm.y[q]) / (2 * eps), 1e-6 * scale * c.ds);
      EXPECT_NEAR(Kr.z[q], (Fp.z[q] - Fm.z[q]) / (2 * eps), 1e-6 * scale * c.ds);
      EXPECT_NEAR(Ks.x[q], Kr.x[q], 1e-12 * scale * c.ds);
      EXPECT_NEAR(Ks.y[q], Kr.y[q], 1e-12 * scale * c.ds);
      EXPECT_NEAR(Ks.z[q], Kr.z[q], 1e-12 * scale * c.ds);
      EXPECT_NEAR(Zs.x[q], Z.x[q], 1e-12);
      EXPECT_NEAR(Zs.y[q], Z.y[q], 1e-12);
      EXPECT_NEAR(Zs.z[q], Z.z[q], 1e-12);
      EXPECT_NEAR(Z.x[q] - c.prm.lam * KZ.x[q], R.x[q], 1e-12);
      EXPECT_NEAR(Z.y[q] - c.prm.lam * KZ.y[q], R.y[q], 1e-12);
      EXPECT_NEAR(Z.z[q] - c.prm.lam * KZ.z[q], R.z[q], 1e-12);
    }
}

// In float, as the solver runs it (tolerance 1e-4 h, h = 2 ds): a stiff case converges on lanes
// and its f* is double's within what the tolerance allows. Float holds positions of size 1 to
// eps / 2 = 3e-8, which |lam J| multiplies in the residual: it must stay well under 1e-4 h /
// 3e-8 (here 2e-6 / 3e-8 = 67), so lam kappa / ds^4 = 1 (|lam J| about 16), not 40.
TEST(Bending, FloatNewtonConvergesOnLanes) {
  stiff_case c(8, 1.0);
  fiber_block<float> X0(c.nf, c.np), f(c.nf, c.np);
  for (std::size_t q = 0; q < X0.x.size(); ++q)
    X0.x[q] = float(c.X0.x[q]), X0.y[q] = float(c.X0.y[q]), X0.z[q] = float(c.X0.z[q]);
  newton_params<float> p;
  p.lam = float(c.prm.lam), p.tol = 1e-4f * 0.02f, p.max_iter = 30, p.open = true;
  p.bending = float(c.kappa);
  const tension_law<float> law{law_kind::linear, 2.0f, 0.0f};
  simd::newton_work<float> w;
  w.resize(c.np);
  const int it = simd::newton_lanes(law, float(c.ds), p, X0.cview(), f.view(), 0, w);
  EXPECT_GE(it, 1);
  EXPECT_LE(it, 6);
  fiber_block<double> fd(c.nf, c.np);
  ref::newton_work<double> wd;
  wd.resize(c.np);
  for (int l = 0; l < c.nf; ++l)
    ref::newton_fiber(c.law, c.ds, c.prm, c.X0.cview(), fd.view(), l, wd);
  double fmax = 0, err = 0;
  for (int l = 0; l < c.nf; ++l)
    for (int k = 0; k < c.np; ++k) {
      const auto q = fd.view().at(k, l);
      fmax = std::max({fmax, std::abs(fd.x[q]), std::abs(fd.y[q]), std::abs(fd.z[q])});
      err = std::max({err, std::abs(f.x[q] - fd.x[q]), std::abs(f.y[q] - fd.y[q]),
                      std::abs(f.z[q] - fd.z[q])});
    }
  // |f* - f*_double| <= (tol / lam) (1 + |lam J|) + round-off: X* is within tol of the solution
  EXPECT_LE(err, 1e-4 * 0.02 / c.prm.lam * 17 + 1e-5 * fmax) << "of " << fmax;
}

}  // namespace
