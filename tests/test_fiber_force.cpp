// Fiber forces (34)-(38)/(56), the link force g (37) and its Jacobian G (67), the laws (58)-(61).
// Truth: momentum and angular momentum conservation, finite differences, the eigenstructure of G
// and the closed form of the force on a regular polygon.
#include <gtest/gtest.h>

#include <vector>

#include "kernels/fiber_force.hpp"
#include "test_util.hpp"

namespace {

using namespace ff;
using test::ld;

vec3<double> unit(test::rng& g) {
  vec3<double> v{test::uniform(g, -1, 1), test::uniform(g, -1, 1), test::uniform(g, -1, 1)};
  return (1 / norm(v)) * v;
}

fiber_block<double> forces_of(const tension_law<double>& law, double ds,
                              const fiber_block<double>& X) {
  fiber_block<double> f(X.nf, X.np);
  ref::fiber_force(law, ds, X.cview(), f.view());
  return f;
}

// sigma' against central differences of sigma, away from the slack law's kink at t0.
TEST(FiberForce, TensionLawDerivative) {
  for (const auto& law : test::all_laws(3.0))
    for (double t = 0.05; t < 2.5; t += 0.0173) {
      if (std::abs(t - law.t0) < 1e-3) continue;
      const double d = 1e-6;
      const double fd = (law.sigma(t + d) - law.sigma(t - d)) / (2 * d);
      EXPECT_NEAR(law.dsigma(t), fd, 1e-7 * (1 + std::abs(fd))) << int(law.kind) << " t " << t;
      EXPECT_NEAR(law.sigma(t), double(test::sigma_of(law, t)), 1e-15 * (1 + law.sigma(t)));
      EXPECT_GE(law.sigma(t), 0.0);  // (58)-(61): tension, non-decreasing
      EXPECT_GE(law.dsigma(t), 0.0);
    }
}

// For a random closed fiber and each law: sum_k f_k = 0 and sum_k X_k x f_k = 0.
TEST(FiberForce, NetForceAndTorqueVanish) {
  for (int trial = 0; trial < 4; ++trial) {
    test::rng g(50 + trial);
    const fiber_block<double> X = test::random_closed_fiber(40, g);
    const double ds = test::mean_link(X);
    int slack_links = 0;  // the slack law sees both slack and taut links on this fiber
    for (int k = 0; k < X.np; ++k)
      slack_links += norm(test::get_point(X, (k + 1) % X.np) - test::get_point(X, k)) < 0.9 * ds;
    EXPECT_GT(slack_links, 0);
    EXPECT_LT(slack_links, X.np);
    for (const auto& law : test::all_laws()) {
      const fiber_block<double> f = forces_of(law, ds, X);
      ld F[3] = {0, 0, 0}, M[3] = {0, 0, 0}, fs = 0, ms = 0;
      for (int k = 0; k < X.np; ++k) {
        const vec3<double> x = test::get_point(X, k), fk = test::get_point(f, k);
        const vec3<double> m = cross(x, fk);
        F[0] += fk.x, F[1] += fk.y, F[2] += fk.z;
        M[0] += m.x, M[1] += m.y, M[2] += m.z;
        fs += norm(fk), ms += norm(fk) * norm(x);
      }
      for (int s = 0; s < 3; ++s) {
        EXPECT_LT(std::abs(F[s]) / fs, 1e-13) << int(law.kind);
        EXPECT_LT(std::abs(M[s]) / ms, 1e-13) << int(law.kind);
      }
    }
  }
}

// Link vectors r with stretch |r|/ds in [0.2, 2], away from the slack kink.
std::vector<vec3<double>> sample_links(double ds, test::rng& g) {
  std::vector<vec3<double>> r;
  while (r.size() < 200) {
    const double t = test::uniform(g, 0.2, 2.0);
    if (std::abs(t - 0.9) > 1e-3) r.push_back((t * ds) * unit(g));
  }
  return r;
}

TEST(FiberForce, LinkJacobianMatchesFiniteDifferences) {
  test::rng g(60);
  const double ds = 0.013;
  for (const auto& law : test::all_laws())
    for (const auto& r : sample_links(ds, g)) {
      const mat3<double> G = ref::link_jacobian(law, r, ds);
      const double d = 1e-6 * norm(r);
      double err = 0, size = 0;
      for (int j = 0; j < 3; ++j) {
        vec3<double> rp = r, rm = r;
        (&rp.x)[j] += d, (&rm.x)[j] -= d;
        const vec3<double> col =
            (1 / (2 * d)) * (ref::link_force(law, rp, ds) - ref::link_force(law, rm, ds));
        for (int i = 0; i < 3; ++i) {
          err = std::max(err, std::abs(G.a[i][j] - (&col.x)[i]));
          size = std::max(size, std::abs(G.a[i][j]));
        }
      }
      if (size > 0) {
        EXPECT_LT(err / size, 1e-6) << int(law.kind);
      } else {
        EXPECT_EQ(err, 0.0);  // slack link: no force, no stiffness
      }
    }
}

// G is symmetric with eigenvector e = r/|r| (eigenvalue sigma'/ds) and the plane normal to e
// (eigenvalue sigma/|r|, twice): so it is positive semidefinite when the law satisfies (58)-(61).
TEST(FiberForce, LinkJacobianEigenstructure) {
  test::rng g(61);
  const double ds = 0.013;
  for (const auto& law : test::all_laws())
    for (const auto& r : sample_links(ds, g)) {
      const mat3<double> G = ref::link_jacobian(law, r, ds);
      const double len = norm(r), t = len / ds;
      const double along = double(test::dsigma_of(law, t) / ds),
                   across = double(test::sigma_of(law, t) / len);
      const double scale = std::max(along, across) + 1e-300;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) EXPECT_NEAR(G.a[i][j], G.a[j][i], 1e-15 * scale);
      const vec3<double> e = (1 / len) * r;
      const vec3<double> q = unit(g), p = (1 / norm(cross(e, q))) * cross(e, q);
      EXPECT_LT(norm(G * e - along * e), 1e-13 * scale) << int(law.kind);
      EXPECT_LT(norm(G * p - across * p), 1e-13 * scale) << int(law.kind);
      for (int trial = 0; trial < 5; ++trial) {
        const vec3<double> x = unit(g);
        EXPECT_GE(dot(x, G * x), -1e-14 * scale);
      }
      // g(r) itself is sigma(t) along e
      EXPECT_LT(norm(ref::link_force(law, r, ds) - double(test::sigma_of(law, t)) * e),
                1e-14 * (1 + double(test::sigma_of(law, t))));
    }
}

TEST(FiberForce, ZeroLinkHasNoForceAndIsotropicStiffness) {
  const double ds = 0.02;
  for (const auto& law : test::all_laws()) {
    const vec3<double> g0 = ref::link_force(law, vec3<double>{0, 0, 0}, ds);
    EXPECT_EQ(norm(g0), 0.0);
    const mat3<double> G = ref::link_jacobian(law, vec3<double>{0, 0, 0}, ds);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        EXPECT_NEAR(G.a[i][j], i == j ? double(test::dsigma_of(law, 0)) / ds : 0.0, 1e-12);
  }
}

// Regular polygon of np points on a circle of radius a: every link has length L = 2a sin(pi/np),
// each unit link vector has inward component sin(pi/np), so f_k = -(2 sigma(L/ds) sin(pi/np)/ds)
// (X_k - c)/a.
TEST(FiberForce, RegularPolygonClosedForm) {
  const vec3<double> c{0.5, 0.25, 0.75};
  for (int np : {3, 7, 40, 128})
    for (double a : {0.05, 0.2})
      for (double stretch : {0.8, 1.0, 1.3}) {
        const double L = 2 * a * std::sin(M_PI / np), ds = L / stretch;
        fiber_block<double> X(1, np);
        for (int k = 0; k < np; ++k) test::set_point(X, k, test::circle_point(c, a, k, np));
        for (const auto& law : test::all_laws(5.0)) {
          const fiber_block<double> f = forces_of(law, ds, X);
          const double sig = double(test::sigma_of(law, ld(L) / ds));
          const double mag = 2 * sig * std::sin(M_PI / np) / ds;
          const double tol = test::polygon_tolerance(law, L / ds, L, norm(c) + a, np);
          for (int k = 0; k < np; ++k) {
            const vec3<double> want = (-mag / a) * (test::get_point(X, k) - c);
            EXPECT_LE(norm(test::get_point(f, k) - want), tol * mag)
                << "np " << np << " law " << int(law.kind) << " stretch " << stretch;
          }
        }
      }
}

}  // namespace
