// The implicit coupling's fiber kernels (kernels/fiber_jacobian.hpp): K z against central
// differences of the force (tethers included), the preconditioner's solve against the equation
// it solves re-applied, and simd:: against ref:: on lane batches of fibers.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "kernels/fiber_jacobian.hpp"
#include "test_util.hpp"

namespace {

using namespace ff;

// nf wavy closed fibers (np points, stretched 0.9 .. 1.3: every law's links carry tension).
fiber_block<double> wavy(int nf, int np, double ds, unsigned seed) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> d(-0.2, 0.2);
  fiber_block<double> X(nf, np);
  for (int l = 0; l < nf; ++l) {
    const double a = (0.9 + 0.4 * l / nf) * np * ds / (2 * M_PI), ph = d(g);
    for (int k = 0; k < np; ++k) {
      const double t = 2 * M_PI * k / np;
      const index_t q = X.view().at(k, l);
      X.x[q] = 0.5 + a * std::cos(t) * (1 + 0.05 * std::sin(3 * t + ph));
      X.y[q] = 0.5 + a * std::sin(t);
      X.z[q] = 0.5 + 0.05 * a * std::cos(2 * t + ph) + 0.002 * d(g);
    }
  }
  X.fill_padding();
  return X;
}

fiber_block<double> random_like(const fiber_block<double>& X, unsigned seed) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> d(-1, 1);
  fiber_block<double> z(X.nf, X.np);
  for (auto* v : {&z.x, &z.y, &z.z})
    for (auto& e : *v) e = d(g);
  z.fill_padding();
  return z;
}

// The force with its tethers -kappa (X - Y) (as Newton's residual has it), fiber l.
vec3<double> force_at(const tension_law<double>& law, double ds, const newton_params<double>& p,
                      const fiber_block<double>& X, int k, int l) {
  fiber_block<double> f(X.nf, X.np);
  ref::fiber_force(law, ds, X.cview(), f.view(), l, p.open);
  vec3<double> v = ref::point_of(f.cview(), k, l);
  if (p.kappa) {
    const double kap = p.kappa[X.view().at(k, l)];
    v = v - kap * (ref::point_of(X.cview(), k, l) - ref::point_of(p.anchor, k, l));
  }
  return v;
}

// K z = d/de f(X + e z) at e = 0, by central differences (step 1e-6 of the fiber's size).
void check_against_differences(bool open, bool tethers) {
  const int np = 24, nf = 3;
  const double ds = 0.01, e = 1e-6;
  const fiber_block<double> X = wavy(nf, np, ds, 5), z = random_like(X, 6);
  aligned_vector<double> kappa(X.x.size(), 300.0);
  newton_params<double> p;
  p.open = open;
  if (tethers) p.kappa = kappa.data(), p.anchor = X.cview();
  for (const auto& law : test::all_laws(2.0)) {
    fiber_block<double> Kz(nf, np);
    for (int l = 0; l < nf; ++l)
      ref::fiber_jacobian(law, ds, p, X.cview(), z.cview(), Kz.view(), l);
    fiber_block<double> Xp = X, Xm = X;
    for (size_t q = 0; q < X.x.size(); ++q) {
      Xp.x[q] += e * z.x[q], Xp.y[q] += e * z.y[q], Xp.z[q] += e * z.z[q];
      Xm.x[q] -= e * z.x[q], Xm.y[q] -= e * z.y[q], Xm.z[q] -= e * z.z[q];
    }
    double worst = 0, size = 0;
    for (int l = 0; l < nf; ++l)
      for (int k = 0; k < np; ++k) {
        const vec3<double> fd =
            (0.5 / e) * (force_at(law, ds, p, Xp, k, l) - force_at(law, ds, p, Xm, k, l));
        const vec3<double> kz = ref::point_of(Kz.cview(), k, l);
        worst = std::max(worst, norm(kz - fd)), size = std::max(size, norm(fd));
      }
    EXPECT_GT(size, 0.0);
    EXPECT_LT(worst, 1e-6 * size) << "law " << int(law.kind) << " open " << open;
  }
}

TEST(FiberJacobian, MatchesDifferencesOfTheForce) { check_against_differences(false, false); }
TEST(FiberJacobian, OpenFibersMatchDifferences) { check_against_differences(true, false); }
TEST(FiberJacobian, TethersAddMinusKappa) { check_against_differences(false, true); }

// Z = (I - lam K)^-1 R: re-applied, Z - lam K Z = R (both fiber kinds, with tethers).
TEST(FiberJacobian, PreconditionerSolvesItsEquation) {
  const int np = 30, nf = 2;
  const double ds = 0.01;
  const fiber_block<double> X = wavy(nf, np, ds, 7), R = random_like(X, 8);
  aligned_vector<double> kappa(X.x.size(), 50.0);
  for (bool open : {false, true}) {
    newton_params<double> p;
    p.lam = 2e-6, p.open = open, p.kappa = kappa.data(), p.anchor = X.cview();
    ref::newton_work<double> w;
    w.resize(np);
    const tension_law<double> law{law_kind::quadratic, 3.0, 0};
    fiber_block<double> Z(nf, np), KZ(nf, np);
    for (int l = 0; l < nf; ++l) {
      ref::coupling_precondition(law, ds, p, X.cview(), R.cview(), Z.view(), l, w);
      ref::fiber_jacobian(law, ds, p, X.cview(), Z.cview(), KZ.view(), l);
    }
    double worst = 0, lamk = 0;
    for (int l = 0; l < nf; ++l)
      for (int k = 0; k < np; ++k) {
        const vec3<double> z = ref::point_of(Z.cview(), k, l), kz = ref::point_of(KZ.cview(), k, l);
        worst = std::max(worst, norm(z - p.lam * kz - ref::point_of(R.cview(), k, l)));
        lamk = std::max(lamk, norm(p.lam * kz));
      }
    EXPECT_GT(lamk, 0.05);  // the fiber's part is not negligible beside I
    EXPECT_LT(worst, 1e-12) << "open " << open;
  }
}

// simd:: on lane batches = ref:: fiber by fiber (to a few ulps: the same operations, fused or
// not by the compiler), in double and float, every law, closed and open.
template <class T>
void check_simd(bool open) {
  const int np = 20, nf = 2 * simd::width<T> + 3;
  const double ds = 0.01;
  const fiber_block<double> Xd = wavy(nf, np, ds, 11), zd = random_like(Xd, 12);
  fiber_block<T> X(nf, np), z(nf, np), a(nf, np), b(nf, np);
  for (size_t q = 0; q < Xd.x.size(); ++q) {
    X.x[q] = T(Xd.x[q]), X.y[q] = T(Xd.y[q]), X.z[q] = T(Xd.z[q]);
    z.x[q] = T(zd.x[q]), z.y[q] = T(zd.y[q]), z.z[q] = T(zd.z[q]);
  }
  aligned_vector<T> kappa(X.x.size(), T(20));
  newton_params<T> p;
  p.lam = T(1e-6), p.open = open, p.kappa = kappa.data(), p.anchor = X.cview();
  ref::newton_work<T> wr;
  simd::newton_work<T> ws;
  wr.resize(np), ws.resize(np);
  const T tol = 64 * std::numeric_limits<T>::epsilon();
  for (const auto& ld : test::all_laws(2.0)) {
    const tension_law<T> law{ld.kind, T(ld.k), T(ld.t0)};
    for (int l = 0; l < nf; ++l)
      ref::fiber_jacobian(law, T(ds), p, X.cview(), z.cview(), a.view(), l);
    for (int l = 0; l < X.ld; l += simd::width<T>)
      simd::fiber_jacobian(law, T(ds), p, X.cview(), z.cview(), b.view(), l);
    for (int l = 0; l < nf; ++l)
      for (int k = 0; k < np; ++k) {
        const index_t q = X.view().at(k, l);
        const T s = T(1) + std::abs(a.x[q]) + std::abs(a.y[q]) + std::abs(a.z[q]);
        ASSERT_NEAR(b.x[q], a.x[q], tol * s) << k << " " << l;
        ASSERT_NEAR(b.y[q], a.y[q], tol * s);
        ASSERT_NEAR(b.z[q], a.z[q], tol * s);
      }
    for (int l = 0; l < nf; ++l)
      ref::coupling_precondition(law, T(ds), p, X.cview(), z.cview(), a.view(), l, wr);
    for (int l = 0; l < X.ld; l += simd::width<T>)
      simd::coupling_precondition(law, T(ds), p, X.cview(), z.cview(), b.view(), l, ws);
    for (int l = 0; l < nf; ++l)
      for (int k = 0; k < np; ++k) {
        const index_t q = X.view().at(k, l);
        ASSERT_NEAR(b.x[q], a.x[q], tol * 4);
        ASSERT_NEAR(b.y[q], a.y[q], tol * 4);
        ASSERT_NEAR(b.z[q], a.z[q], tol * 4);
      }
  }
}

TEST(FiberJacobian, SimdMatchesRefDouble) { check_simd<double>(false), check_simd<double>(true); }
TEST(FiberJacobian, SimdMatchesRefFloat) { check_simd<float>(false), check_simd<float>(true); }

}  // namespace
