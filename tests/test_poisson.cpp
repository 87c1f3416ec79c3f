// The projection (51)-(53): the Fourier-Toeplitz solve of D.G p = rhs (wide central stencil,
// checkerboard null space gauged to zero mean on the 8 parity sub-lattices), ref::divergence and
// ref::grad_correct. Truth: a manufactured solution with the stencil written here, and the
// divergence of the projected field computed here.
#include <gtest/gtest.h>

#include <array>
#include <limits>
#include <utility>
#include <vector>

#include "kernels/fourier_toeplitz.hpp"
#include "kernels/stencil.hpp"
#include "test_util.hpp"

namespace {

using namespace ff;
using test::ld;
using test::pmod;

// Lattice index with periodic wrap.
struct wrapped {
  grid_shape g;
  index_t operator()(int i, int j, int k) const {
    return g.at(pmod(i, g.n), pmod(j, g.n), pmod(k, g.n));
  }
};

template <class F>
void for_lattice(int n, F&& body) {
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) body(i, j, k);
}

// rhs = D.G p = sum_s (p(x + 2h e_s) - 2 p(x) + p(x - 2h e_s)) / (4 h^2), in long double.
template <class T>
scalar_field<T> wide_laplacian(const scalar_field<T>& p) {
  const int n = p.g.n;
  const ld h = ld(1) / n;
  const wrapped at{p.g};
  scalar_field<T> r(p.g);
  const T* v = p.data();
  for_lattice(n, [&](int i, int j, int k) {
    const ld c = 6 * ld(v[at(i, j, k)]);
    const ld s = ld(v[at(i + 2, j, k)]) + v[at(i - 2, j, k)] + v[at(i, j + 2, k)] +
                 v[at(i, j - 2, k)] + v[at(i, j, k + 2)] + v[at(i, j, k - 2)];
    r.v[at(i, j, k)] = T((s - c) / (4 * h * h));
  });
  return r;
}

template <class T>
std::array<ld, 8> sublattice_means(const scalar_field<T>& p) {
  const int n = p.g.n;
  std::array<ld, 8> m{};
  for_lattice(n, [&](int i, int j, int k) {
    m[i % 2 + 2 * (j % 2) + 4 * (k % 2)] += p.v[p.g.at(i, j, k)];
  });
  for (ld& v : m) v /= ld(n) * n * n / 8;
  return m;
}

template <class T>
void remove_sublattice_means(scalar_field<T>& p) {
  const std::array<ld, 8> m = sublattice_means(p);
  for_lattice(p.g.n, [&](int i, int j, int k) {
    T& v = p.v[p.g.at(i, j, k)];
    v = T(v - m[i % 2 + 2 * (j % 2) + 4 * (k % 2)]);
  });
}

template <class T>
double lattice_max_diff(const scalar_field<T>& a, const scalar_field<T>& b) {
  double m = 0;
  for_lattice(a.g.n, [&](int i, int j, int k) {
    m = std::max(m, double(std::abs(ld(a.v[a.g.at(i, j, k)]) - b.v[b.g.at(i, j, k)])));
  });
  return m;
}

template <class T>
double max_abs_vec(const vec_field<T>& u) {
  double m = 0;
  for (const auto& c : u.c) m = std::max(m, test::max_abs(c));
  return m;
}

// max |D.u| h / max |u| with the central difference D.u = sum_s (u_s(x+h e_s) - u_s(x-h e_s))/2h.
template <class T>
double rel_divergence(const vec_field<T>& u) {
  const wrapped at{u.g};
  double m = 0;
  for_lattice(u.g.n, [&](int i, int j, int k) {
    const ld d = (ld(u[0][at(i + 1, j, k)]) - u[0][at(i - 1, j, k)] + u[1][at(i, j + 1, k)] -
                  u[1][at(i, j - 1, k)] + u[2][at(i, j, k + 1)] - u[2][at(i, j, k - 1)]) /
                 2;
    m = std::max(m, double(std::abs(d)));
  });
  return m / max_abs_vec(u);
}

// rhs = (rho/dt) D.u, D.G p = rhs, u -= (dt/rho) G p.
template <class T>
void project(vec_field<T>& u, T rho, T dt) {
  const T h = T(1) / T(u.g.n);
  scalar_field<T> rhs(u.g), p(u.g);
  ref::divergence(view(std::as_const(u)), h, rho / dt, rhs.data());
  fourier_toeplitz<T> ft(u.g, h);
  ft.solve(rhs.data(), p.data());
  ref::grad_correct(p.data(), h, dt / rho, view(u));
}

template <class T>
scalar_field<T> gauged_random(const grid_shape& g, test::rng& r) {
  scalar_field<T> p(g);
  test::fill_random(p, r);
  remove_sublattice_means(p);
  return p;
}

TEST(Poisson, ManufacturedSolution) {
  for (bool simd : {false, true})
    for (bool padded : {true, false})
      for (int n : {8, 12, 14, 16, 24, 32}) {
        test::rng r(80 + n);
        const grid_shape g = make_shape<double>(n, padded);
        const scalar_field<double> p = gauged_random<double>(g, r), rhs = wide_laplacian(p);
        scalar_field<double> q(g);
        fourier_toeplitz<double> ft(g, 1.0 / n, simd);
        ft.solve(rhs.data(), q.data());
        EXPECT_LT(lattice_max_diff(q, p) / test::max_abs(p.v), 1e-11)
            << "n = " << n << " padded " << padded << " simd " << simd;
      }
}

// The SIMD z-solves against ref::zsolve on a random spectrum: n not a multiple of the lanes
// (the Nyquist column in the scalar tail; n = 14, 30 put it inside the lanes), both precisions.
// Element by element the same arithmetic (vectors, scalars, complex by real): bitwise equal.
template <class T>
void check_zsolve(int n) {
  test::rng r(200 + n);
  spectrum<T> a(n), b(n);
  for (auto& c : a.c) c = std::complex<T>(T(test::uniform(r, -1, 1)), T(test::uniform(r, -1, 1)));
  b.c = a.c;
  aligned_vector<T> scratch(simd::zsolve_scratch_size<T>(n));
  const T h = T(1) / T(n);
  const zsystem<T> zs(n, h);
  ref::zsolve(a, zs, scratch.data());
  simd::zsolve(b, zs, scratch.data());
  double m = 0;
  for (size_t i = 0; i < a.c.size(); ++i) {
    ASSERT_EQ(a.c[i], b.c[i]) << "n " << n << " element " << i;
    m = std::max(m, double(std::abs(a.c[i])));
  }
  EXPECT_GT(m, 0.0);
}

TEST(Poisson, ZsolveSimdMatchesRef) {
  for (int n : {8, 14, 24, 30, 40, 48, 64}) check_zsolve<double>(n), check_zsolve<float>(n);
}

// The phases over plane and row ranges (as a threaded driver calls them) give the same solution.
TEST(Poisson, PhasedSolveOverRanges) {
  const int n = 16;
  test::rng r(90);
  const grid_shape g = make_shape<double>(n);
  const scalar_field<double> p = gauged_random<double>(g, r), rhs = wide_laplacian(p);
  scalar_field<double> q(g);
  fourier_toeplitz<double> ft(g, 1.0 / n);
  ft.forward(rhs.data(), 0, 5), ft.forward(rhs.data(), 5, n);
  ft.zsolve(0, 9), ft.zsolve(9, n);
  ft.inverse(q.data(), 0, 11), ft.inverse(q.data(), 11, n);
  EXPECT_LT(lattice_max_diff(q, p) / test::max_abs(p.v), 1e-11);
}

// The right-hand side of an ungauged field: the solution is that field minus its sub-lattice means.
TEST(Poisson, SolutionHasZeroSublatticeMeans) {
  for (int n : {8, 12, 16}) {
    test::rng r(100 + n);
    const grid_shape g = make_shape<double>(n);
    scalar_field<double> p(g), q(g);
    test::fill_random(p, r);
    for (double& v : p.v) v += 3.0;  // a large mean on every sub-lattice
    const scalar_field<double> rhs = wide_laplacian(p);
    fourier_toeplitz<double> ft(g, 1.0 / n);
    ft.solve(rhs.data(), q.data());
    for (ld m : sublattice_means(q))
      EXPECT_LT(std::abs(double(m)), 1e-12 * test::max_abs(q.v)) << n;
    remove_sublattice_means(p);
    EXPECT_LT(lattice_max_diff(q, p) / test::max_abs(p.v), 1e-11) << n;
  }
}

template <class T>
class ProjectionTest : public ::testing::Test {};
using real_types = ::testing::Types<float, double>;
TYPED_TEST_SUITE(ProjectionTest, real_types);

TYPED_TEST(ProjectionTest, RemovesDivergence) {
  using T = TypeParam;
  for (int n : {8, 12, 16}) {
    test::rng r(110 + n);
    vec_field<T> u(make_shape<T>(n));
    test::fill_random(u, r);
    ASSERT_GT(rel_divergence(u), 0.1);
    project(u, T(1.5), T(0.004));
    EXPECT_LT(rel_divergence(u), test::rel_tol<T>()) << n;
  }
}

// The change is a discrete gradient: orthogonal to the result (G = -D^T), curl-free.
TEST(Projection, IsOrthogonalAndRemovesOnlyAGradient) {
  const int n = 12;
  test::rng r(120);
  vec_field<double> u0(make_shape<double>(n));
  test::fill_random(u0, r);
  vec_field<double> u = u0;
  project(u, 1.0, 0.01);
  const wrapped at{u.g};
  ld inner = 0, energy = 0;
  double curl = 0, dmax = 0;
  auto d = [&](int s, int i, int j, int k) { return ld(u0[s][at(i, j, k)]) - u[s][at(i, j, k)]; };
  for_lattice(n, [&](int i, int j, int k) {
    for (int s = 0; s < 3; ++s) {
      inner += u[s][at(i, j, k)] * d(s, i, j, k);
      energy += ld(u0[s][at(i, j, k)]) * u0[s][at(i, j, k)];
      dmax = std::max(dmax, double(std::abs(d(s, i, j, k))));
    }
    const ld cx = d(2, i, j + 1, k) - d(2, i, j - 1, k) - d(1, i, j, k + 1) + d(1, i, j, k - 1);
    const ld cy = d(0, i, j, k + 1) - d(0, i, j, k - 1) - d(2, i + 1, j, k) + d(2, i - 1, j, k);
    const ld cz = d(1, i + 1, j, k) - d(1, i - 1, j, k) - d(0, i, j + 1, k) + d(0, i, j - 1, k);
    curl = std::max({curl, double(std::abs(cx)), double(std::abs(cy)), double(std::abs(cz))});
  });
  EXPECT_LT(std::abs(double(inner / energy)), 1e-12);
  EXPECT_LT(curl / dmax, 1e-12);
}

double max_change(const vec_field<double>& a, const vec_field<double>& b) {
  double m = 0;
  for (int s = 0; s < 3; ++s) m = std::max(m, test::max_diff(a.c[s], b.c[s]));
  return m;
}

TEST(Projection, LeavesDivergenceFreeFieldsUnchanged) {
  const int n = 16;
  const double h = 1.0 / n;
  vec_field<double> u0(make_shape<double>(n));
  for_lattice(n, [&](int i, int j, int k) {
    const index_t q = u0.g.at(i, j, k);
    u0[0][q] = std::sin(2 * M_PI * j * h), u0[1][q] = std::sin(2 * M_PI * k * h);
    u0[2][q] = std::sin(2 * M_PI * i * h);
  });
  vec_field<double> u = u0;
  project(u, 1.0, 0.01);
  EXPECT_LT(max_change(u, u0) / max_abs_vec(u0), 1e-12);
  // the discrete curl of a random potential A: D.(D x A) = 0 up to round-off only
  test::rng r(130);
  vec_field<double> A(u0.g), w(u0.g);
  test::fill_random(A, r);
  const wrapped at{u0.g};
  auto D = [&](int s, int c, int i, int j, int k) {  // central difference of A_c along axis s
    const int e[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    return (A[c][at(i + e[s][0], j + e[s][1], k + e[s][2])] -
            A[c][at(i - e[s][0], j - e[s][1], k - e[s][2])]) /
           (2 * h);
  };
  for_lattice(n, [&](int i, int j, int k) {
    const index_t q = u0.g.at(i, j, k);
    w[0][q] = D(1, 2, i, j, k) - D(2, 1, i, j, k);
    w[1][q] = D(2, 0, i, j, k) - D(0, 2, i, j, k);
    w[2][q] = D(0, 1, i, j, k) - D(1, 0, i, j, k);
  });
  vec_field<double> w1 = w;
  project(w1, 1.0, 0.01);
  EXPECT_LT(max_change(w1, w) / max_abs_vec(w), 1e-12);
}

}  // namespace

// The shipped wisdom (kernels/fftw_wisdom.inc) still matches the plane transforms' layout: with
// FFTW_WISDOM_ONLY a plan exists for the usual grids. A stale file would silently fall back to
// FFTW_ESTIMATE (correct, reproducible, and 10-25% slower).
TEST(Poisson, ShippedWisdomCoversTheUsualGrids) {
  ASSERT_TRUE(ff::shipped_wisdom<double>());
  ASSERT_TRUE(ff::shipped_wisdom<float>());
  for (int n : {32, 64, 128}) {
    const ff::grid_shape g = ff::make_shape<double>(n);
    ff::spectrum<double> sp(n);
    ff::aligned_vector<double> plane(g.sz);
    std::lock_guard<std::mutex> lock(ff::fftw_planner_mutex());
    for (bool fwd : {true, false}) {
      auto p = ff::fftw_api<double>::plan_plane(n, int(g.sy), plane.data(), sp.plane(0), fwd,
                                                FFTW_MEASURE | FFTW_WISDOM_ONLY);
      EXPECT_NE(p, nullptr) << "n " << n << (fwd ? " forward" : " inverse");
      if (p) ff::fftw_api<double>::destroy(p);
    }
  }
}
