// A user's own structure in runs, each against an independent truth: a ring across the periodic
// box's corner moves as the ring in the middle; Kolmogorov flow reaches the scheme's exact
// steady state, and its dissipation is the force's power; a uniform force accelerates the mean
// flow as f t / rho; a ring's energy is the law's integral; kinetic plus elastic energy falls by
// the integrated dissipation. (Not under the sanitizers: test_own_structure.cpp's restarts are.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "solver/api/simulation.hpp"

namespace {

using ff::simulation;

// An ellipse of n points (semi-axes a, b) centred on (cx, cy) in z = 1/2, as inline points;
// wrap: each coordinate taken into [0, 1).
std::string ring(double cx, double cy, double a, double b, int n, bool wrap) {
  std::ostringstream os;
  os.precision(17);
  os << "[[fibers]]\nlaw = \"linear\"\nstiffness = 1.0\nspacing = 0.03\npoints = [";
  for (int k = 0; k < n; ++k) {
    const double t = 2 * M_PI * k / n;
    double x = cx + a * std::cos(t), y = cy + b * std::sin(t);
    if (wrap) x -= std::floor(x), y -= std::floor(y);
    os << (k ? ", " : "") << "[" << x << ", " << y << ", 0.5]";
  }
  os << "]\n";
  return os.str();
}

const std::string head = "scene = \"fibers\"\ngrid = 32\n";

// The largest distance, modulo the box, between two runs' points after the second is moved by
// (sx, sy, 0).
double distance(const std::vector<double>& p, const std::vector<double>& q, double sx, double sy) {
  double m = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    double d = q[i] + (i % 3 == 0 ? sx : i % 3 == 1 ? sy : 0) - p[i];
    m = std::max(m, std::abs(d - std::round(d)));
  }
  return m;
}

class AcrossTheCorner : public ::testing::TestWithParam<const char*> {};
INSTANTIATE_TEST_SUITE_P(Interaction, AcrossTheCorner, ::testing::Values("paper", "divfree"));

// The middle ring moved by N/2 nodes in x and y sits on the box's corner, across both seams:
// given wrapped into [0, 1) or unwrapped, it moves as the middle one, to round-off, and its
// length and area are the middle one's.
TEST_P(AcrossTheCorner, TheRingMovesAsTheRingInTheMiddle) {
  const std::vector<std::string> sets = {std::string("interaction=") + GetParam()};
  simulation mid =
      simulation::from_text(head + ring(0.5, 0.5, 0.24, 0.16, 80, false), "m.toml", sets, {});
  const auto d0 = mid.step(20);
  for (bool wrap : {true, false}) {
    simulation c =
        simulation::from_text(head + ring(0, 0, 0.24, 0.16, 80, wrap), "c.toml", sets, {});
    const auto d = c.step(20);
    const double dist = distance(mid.points(), c.points(), 0.5, 0.5);
    std::printf("%s, %s: %.2e from the middle ring\n", GetParam(), wrap ? "wrapped" : "unwrapped",
                dist);
    EXPECT_LT(dist, 1e-12);
    EXPECT_NEAR(d.at("fibers0_length"), d0.at("fibers0_length"), 1e-12);
    EXPECT_NEAR(d.at("fibers0_area"), d0.at("fibers0_area"), 1e-12);
    EXPECT_NEAR(d.at("kinetic_energy"), d0.at("kinetic_energy"), 1e-12 * d0.at("kinetic_energy"));
  }
}

// A circle of n points at radius r across the corner: its length and area are the polygon's,
// 2 n r sin(pi / n) and n r^2 sin(2 pi / n) / 2, and its energy at stretch 1 (every link the
// CSV's mean length) the linear law's k t^2 / 2 times dq and its length.
TEST(OwnStructure, ACircleAcrossTheSeamsHasThePolygonsLengthAreaAndEnergy) {
  const int n = 64;
  const double r = 0.2;
  simulation c =
      simulation::from_text(head + ring(0, 0, r, r, n, true), "c.toml", {"fluid.mu=0.1"}, {});
  const auto d = c.diagnostics();
  const double len = 2 * n * r * std::sin(M_PI / n), area = n * r * r * std::sin(2 * M_PI / n) / 2;
  EXPECT_NEAR(d.at("fibers0_length"), len, 1e-13);
  EXPECT_NEAR(d.at("fibers0_area"), area, 1e-13);
  EXPECT_NEAR(d.at("elastic_energy"), 1.0 * 0.03 * len / 2, 1e-13);
  EXPECT_EQ(d.at("kinetic_energy"), 0.0);
}

// sum over the lattice of a field, times h^3 (a lattice_array of doubles).
double lattice_sum(const ff::lattice_array& a,
                   const std::function<double(double, int, int, int)>& f) {
  const double* p = static_cast<const double*>(a.data);
  double s = 0;
  for (int k = 0; k < a.n; ++k)
    for (int j = 0; j < a.n; ++j)
      for (int i = 0; i < a.n; ++i) s += f(p[k * a.sz + j * a.sy + i], i, j, k);
  return s / (double(a.n) * a.n * a.n);
}

// Kolmogorov flow, the fluid alone: f = A e cos(2 pi k x_m + phase) on a lattice axis m reaches
// u = A e cos(2 pi k x_m + phase) / (mu lambda_h), lambda_h = (2 - 2 cos(2 pi k h)) / h^2 (its
// advection is zero), and there the dissipation equals the force's power sum f.u h^3.
struct kolmogorov_case {
  const char* name;
  int c, m, k;  // velocity component, axis of variation, wavenumber
  double phase;
};
class Kolmogorov : public ::testing::TestWithParam<kolmogorov_case> {};
INSTANTIATE_TEST_SUITE_P(Forces, Kolmogorov,
                         ::testing::Values(kolmogorov_case{"ux_of_y", 0, 1, 1, 0.0},
                                           kolmogorov_case{"uz_of_x", 2, 0, 2, M_PI / 3}),
                         [](const auto& i) { return std::string(i.param.name); });
TEST_P(Kolmogorov, ReachesTheSchemesExactSteadyState) {
  const kolmogorov_case& q = GetParam();
  const int n = 16;
  const double mu = 1.0, a = 0.5, h = 1.0 / n;
  std::ostringstream os;
  os.precision(17);
  double amp[3] = {0, 0, 0};
  int wave[3] = {0, 0, 0};
  amp[q.c] = a, wave[q.m] = q.k;
  os << "scene = \"fibers\"\ngrid = " << n << "\nsteps = 800\ndt = 0.001\n[fluid]\nmu = " << mu
     << "\n[fluid.body_force]\namplitude = [" << amp[0] << ", " << amp[1] << ", " << amp[2]
     << "]\nwavenumber = [" << wave[0] << ", " << wave[1] << ", " << wave[2]
     << "]\nphase = " << q.phase << "\n";
  simulation s = simulation::from_text(os.str(), "k.toml", {}, {});
  const auto d = s.step(800);
  const double lam = (2 - 2 * std::cos(2 * M_PI * q.k * h)) / (h * h);
  auto force = [&](int i, int j, int k) {
    const int at[3] = {i, j, k};
    return a * std::cos(2 * M_PI * q.k * at[q.m] * h + q.phase);
  };
  double err = 0;
  for (int c = 0; c < 3; ++c)
    lattice_sum(s.field(c), [&](double u, int i, int j, int k) {
      const double want = c == q.c ? force(i, j, k) / (mu * lam) : 0.0;
      err = std::max(err, std::abs(u - want) / (a / (mu * lam)));
      return 0.0;
    });
  std::printf("%s: %.2e of the exact steady state\n", q.name, err);
  EXPECT_LT(err, 1e-6);
  const double power =
      lattice_sum(s.field(q.c), [&](double u, int i, int j, int k) { return force(i, j, k) * u; });
  EXPECT_NEAR(d.at("dissipation") / power, 1.0, 1e-6) << power;
}

// A uniform force on a free structure (a tube of rings, whose own forces sum to zero): the
// fluid's mean velocity grows as f t / rho, to round-off, for each interaction and coupling.
// Stokes flow: the paper's upwind advection u^n . D+- u^{n+1} is not in conservation form, so
// with it the mean drifts (5e-6 of f t / rho here); the fluid alone, uniform, has none.
class UniformForce : public ::testing::TestWithParam<std::vector<std::string>> {};
INSTANTIATE_TEST_SUITE_P(
    Methods, UniformForce,
    ::testing::Values(std::vector<std::string>{"fluid.convection=false"},
                      std::vector<std::string>{"fluid.convection=false", "interaction=divfree"},
                      std::vector<std::string>{"fluid.convection=false", "coupling=implicit"},
                      std::vector<std::string>{"fluid.convection=true", "fibers"}));
TEST_P(UniformForce, TheMeanVelocityGrowsAsForceTimesTimeOverDensity) {
  std::vector<std::string> sets = GetParam();
  const bool alone = sets.back() == "fibers";
  if (alone) sets.pop_back();
  std::ostringstream os;
  os.precision(17);
  os << head << "steps = 40\n[fluid]\nrho = 2.0\n[fluid.body_force]\namplitude = [0.3, 0, -0.1]\n"
     << "wavenumber = [0, 0, 0]\n";
  for (int z = 0; z < 4 && !alone; ++z) {
    os << "[[fibers]]\nlaw = \"slack\"\nstiffness = 100.0\nrest_length = 0.9\nspacing = 0.03\n"
       << "points = [";
    for (int k = 0; k < 60; ++k) {
      const double t = 2 * M_PI * k / 60, r = 0.15 * (1 + 0.05 * std::cos(3 * t));
      os << (k ? ", " : "") << "[" << 0.5 + r * std::cos(t) << ", " << 0.5 + r * std::sin(t) << ", "
         << 0.35 + 0.1 * z << "]";
    }
    os << "]\n";
  }
  simulation s = simulation::from_text(os.str(), "u.toml", sets, {});
  s.step(40);
  const double f[3] = {0.3, 0, -0.1}, t = s.time();
  for (int c = 0; c < 3; ++c) {
    const double mean = lattice_sum(s.field(c), [](double u, int, int, int) { return u; });
    EXPECT_NEAR(mean, f[c] * t / 2.0, 1e-14) << "component " << c;
  }
  if (!alone) {
    EXPECT_GT(s.diagnostics().at("elastic_energy"), 0.0);
  }
}

// A relaxing ellipse: kinetic plus elastic energy falls by the integral of the dissipation
// (the trapezoid rule over every step) within 5%.
TEST(OwnStructure, EnergyFallsByTheIntegratedDissipation) {
  simulation s = simulation::from_text(head + ring(0.5, 0.5, 0.24, 0.16, 80, false), "e.toml",
                                       {"fluid.mu=0.1"}, {});
  auto d = s.diagnostics();
  const double e0 = d.at("kinetic_energy") + d.at("elastic_energy");
  double t = 0, rate = d.at("dissipation"), dissipated = 0;
  for (int i = 0; i < 300; ++i) {
    d = s.step(1);
    dissipated += (d.at("t") - t) * (rate + d.at("dissipation")) / 2;
    t = d.at("t"), rate = d.at("dissipation");
  }
  const double lost = e0 - d.at("kinetic_energy") - d.at("elastic_energy");
  std::printf("energy lost %.5g, dissipated %.5g\n", lost, dissipated);
  ASSERT_GT(lost, 0.1 * e0);
  EXPECT_NEAR(dissipated / lost, 1.0, 0.05);
}

}  // namespace
