// [[sources]] and their loads, each against an independent truth: the flux out of a box around
// a source is its strength (the discrete divergence, exact), a lone source's less the uniform
// sink's share; the sources' power is what the steps dissipate in a steady Stokes flow; a
// windkessel with its valve shut decays as exp(-t / (R_d C)); a pair's flow reverses with its
// reservoir's pressure (the box's mirror symmetry); the beats' analysis
// against a made-up loop of known area; a source that follows a fiber point carries its flux
// with it. The runs for physics are in test_sources_run.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "solver/api/simulation.hpp"
#include "solver/output/beats.hpp"
#include "tests/scene_text.hpp"

namespace {

using ff::simulation;

// sum over the nodes of the box |i - c_i| <= w (each axis) of D.u h^3: the flux through the
// box's faces (central differences telescope).
double box_flux(simulation& s, const int c[3], int w) {
  const ff::lattice_array a[3] = {s.field(0), s.field(1), s.field(2)};
  const int n = a[0].n;
  const double h = 1.0 / n;
  auto u = [&](int d, int i, int j, int k) {
    i = (i + n) % n, j = (j + n) % n, k = (k + n) % n;
    return static_cast<const double*>(a[d].data)[k * a[d].sz + j * a[d].sy + i];
  };
  double f = 0;
  for (int k = c[2] - w; k <= c[2] + w; ++k)
    for (int j = c[1] - w; j <= c[1] + w; ++j)
      for (int i = c[0] - w; i <= c[0] + w; ++i)
        f += (u(0, i + 1, j, k) - u(0, i - 1, j, k) + u(1, i, j + 1, k) - u(1, i, j - 1, k) +
              u(2, i, j, k + 1) - u(2, i, j, k - 1)) /
             (2 * h) * h * h * h;
  return f;
}

class SourceFlux : public ::testing::TestWithParam<double> {};  // the support's radius
INSTANTIATE_TEST_SUITE_P(Radius, SourceFlux, ::testing::Values(0.0, 0.0625));
TEST_P(SourceFlux, TheFluxOutOfABoxAroundASourceIsItsStrength) {
  std::ostringstream os;
  os << "scene = \"fibers\"\ngrid = 32\n[fluid]\nmu = 0.1\n[[sources]]\nposition = [0.3, 0.5, "
        "0.5]\n"
     << "return_position = [0.7, 0.5, 0.5]\nradius = " << GetParam()
     << "\nstrength = [[0.0, 0.01], [0.004, 0.03]]\n[[sources]]\nposition = [0.5, 0.8, 0.2]\n"
     << "strength = 0.005\nradius = " << GetParam() << "\n";
  simulation s = simulation::from_text(os.str(), "pair.toml", {}, {});
  const auto d = s.step(4);
  const double q = 0.01 + 0.02 * std::min(1.0, s.time() / 0.004), lone = 0.005;
  const int src[3] = {10, 16, 16}, ret[3] = {22, 16, 16}, lo[3] = {16, 26, 6};
  const int w = GetParam() > 0 ? 5 : 3;                             // the support inside the box
  const double share = std::pow(2 * w + 1, 3) / std::pow(32.0, 3);  // the uniform sink's
  EXPECT_NEAR(box_flux(s, src, w), q - lone * share, 1e-12) << "source";
  EXPECT_NEAR(box_flux(s, ret, w), -q - lone * share, 1e-12) << "its return";
  EXPECT_NEAR(box_flux(s, lo, w), lone * (1 - share), 1e-12) << "a lone source";
  EXPECT_LT(d.at("max_div"), 1e-10);  // max |D.u - s|
  EXPECT_NEAR(d.at("inflow"), q + lone, 1e-15);
  EXPECT_NEAR(d.at("outflow"), 0.0, 1e-15);
}

// The sources' power is the energy the scheme gives the fluid there. A pair at strength 0.05
// and a lone source of 0.02 (its uniform sink besides) in the unsteady Stokes equations (no
// convection), rho 2, mu 1, steady after 1000 steps at 16^3: what the sources give is what the
// fluid dissipates, which for the scheme's steps, u = P S u (S the sweeps' prod_c
// (I - a delta_cc)^-1, P the projection onto D.u = s), is (rho / dt) sum u.(S^-1 - I) u h^3,
// summed here from u; a = mu dt / (rho h^2) = 0.5. The pressure's own work, sum (D.u) p h^3,
// falls short of it by 45%: the projection corrects the swept field, so p works through S^-1.
TEST(SourcePower, ItIsTheEnergyTheStepsDissipateInASteadyStokesFlow) {
  simulation s = simulation::from_text(
      "scene = \"fibers\"\ngrid = 16\n[fluid]\nrho = 2.0\nmu = 1.0\nconvection = false\n"
      "[[sources]]\nposition = [0.3, 0.5, 0.5]\nreturn_position = [0.7, 0.5, 0.5]\n"
      "radius = 0.125\nstrength = 0.05\n[[sources]]\nposition = [0.5, 0.2, 0.8]\n"
      "radius = 0.125\nstrength = 0.02\n",
      "steady.toml", {}, {});
  s.step(900);
  const double ke = s.diagnostics().at("kinetic_energy");
  const auto d = s.step(100);
  ASSERT_NEAR(d.at("kinetic_energy") / ke, 1.0, 1e-13);  // steady
  const int n = 16;
  const double rho = 2, h = 1.0 / n, dt = s.time() / 1000, a = 1.0 * dt / (rho * h * h);
  const ff::lattice_array f[4] = {s.field(0), s.field(1), s.field(2), s.field(3)};
  for (const auto& c : f) ASSERT_EQ(c.bytes, 8);
  auto at = [&](int c, int i, int j, int k) {
    i = (i + n) % n, j = (j + n) % n, k = (k + n) % n;
    return static_cast<const double*>(f[c].data)[k * f[c].sz + j * f[c].sy + i];
  };
  const double w1[3] = {-a, 1 + 2 * a, -a};
  double dissipated = 0, pressure_work = 0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        for (int c = 0; c < 3; ++c) {
          double su = 0;  // S^-1 u_c at (i, j, k)
          for (int z = -1; z <= 1; ++z)
            for (int y = -1; y <= 1; ++y)
              for (int x = -1; x <= 1; ++x)
                su += w1[x + 1] * w1[y + 1] * w1[z + 1] * at(c, i + x, j + y, k + z);
          dissipated += rho / dt * at(c, i, j, k) * (su - at(c, i, j, k)) * h * h * h;
        }
        const double div = (at(0, i + 1, j, k) - at(0, i - 1, j, k) + at(1, i, j + 1, k) -
                            at(1, i, j - 1, k) + at(2, i, j, k + 1) - at(2, i, j, k - 1)) /
                           (2 * h);
        pressure_work += div * at(3, i, j, k) * h * h * h;
      }
  EXPECT_NEAR(d.at("source_power") / dissipated, 1.0, 1e-9);
  EXPECT_LT(pressure_work / dissipated, 0.6);  // the truth has teeth: p's work is not it
}

// A windkessel whose valve stays shut (its P above the fluid's pressure, which is 0 at rest):
// load_pressure = P = P0 exp(-t / (R_d C)), the exponential integrator exact.
TEST(Windkessel, ItsPressureDecaysAsExpOfMinusTOverRdC) {
  simulation s = simulation::from_text(
      "scene = \"fibers\"\ngrid = 16\n[[sources]]\nposition = [0.5, 0.5, 0.5]\n"
      "return_position = [0.1, 0.1, 0.1]\nresistance = 1.0\nwindkessel = [2.0, 0.05, 4.0]\n"
      "windkessel_pressure = 10.0\nvalve = true\n",
      "wk.toml", {}, {});
  for (int i = 0; i < 5; ++i) {
    const auto d = s.step(40);
    EXPECT_EQ(d.at("outflow"), 0.0);
    EXPECT_NEAR(d.at("load_pressure"), 10.0 * std::exp(-s.time() / (4.0 * 0.05)), 1e-12)
        << "t = " << s.time();
  }
}

// A pair's reservoir sees the pressure at the source against its return's. The box is symmetric
// under x -> 1 - x, which swaps the two supports, so a reservoir of -P gives the flow of +P
// reversed, convection and all (to round-off: 0.207451733 both ways). Measured against the box's
// mean, the law missed it: the same runs gave 0.327 forward and 0.195 back. The dynamic pressure
// is low at both supports, so the box's mean is not halfway between them.
double pair_flow(double p_res) {
  std::ostringstream os;
  os << "scene = \"fibers\"\ngrid = 32\nsteps = 200\n[fluid]\nmu = 0.005\n[[sources]]\n"
     << "position = [0.25, 0.5, 0.5]\nreturn_position = [0.75, 0.5, 0.5]\nradius = 0.1\n"
     << "resistance = 20.0\npressure = " << p_res << "\n";
  simulation s = simulation::from_text(os.str(), "pair.toml", {}, {"double", "simd", 1});
  const std::map<std::string, double> d = s.step(200);
  return d.at("inflow") - d.at("outflow");
}
TEST(PairLoad, ItsFlowReversesWithItsPressure) {
  const double fwd = pair_flow(5.0), back = pair_flow(-5.0);
  std::printf("forward %.9f, back %.9f\n", fwd, back);
  EXPECT_GT(fwd, 0.01);  // a flow, with convection (mu 0.005: the supports' jets)
  EXPECT_NEAR(back / fwd, -1.0, 1e-9);
}

// The beats of a made-up loop: a rectangle in (V, p), filling at p = 1 from V = 1 to 2, then
// ejecting at p = 3 back to 1: stroke work (3 - 1) (2 - 1) = 2, EDV 2, ESV 1, EF 1/2.
TEST(Beats, AMadeUpLoopHasItsArea) {
  ff::beat_series s;
  for (int b = 0; b < 3; ++b)
    for (int i = 0; i < 100; ++i) {
      const double t = b + i / 100.0, u = i / 100.0;
      // eject over [0, 0.25): 2 -> 1 at p = 3; refill over [0.5, 1): 1 -> 2 at p = 1
      const double V = u < 0.25 ? 2 - 4 * u : u < 0.5 ? 1 : 1 + 2 * (u - 0.5);
      const double p = u < 0.25 ? 3 : u < 0.5 ? 2 : 1;
      s.add(t, V, p, u < 0.25 ? 4.0 : 0.0, 0.0);
    }
  s.add(3.0, 2.0, 3.0, 4.0, 0.0);
  const auto beats = ff::beats_of(s, 1.0, 0.0);
  ASSERT_EQ(beats.size(), 3u);
  for (const auto& b : beats) {
    EXPECT_DOUBLE_EQ(b["end_diastolic_volume"].get<double>(), 2.0);
    EXPECT_DOUBLE_EQ(b["end_systolic_volume"].get<double>(), 1.0);
    EXPECT_DOUBLE_EQ(b["ejection_fraction"].get<double>(), 0.5);
    EXPECT_NEAR(b["stroke_work"].get<double>(), 2.0, 0.05);  // (the trapezoids at the corners)
  }
}

// A source that follows a fiber point: two rings (in x z planes at y = 0.35 and 0.65) carried
// in x by a uniform body force, the source at point 15 of fiber 1, its return fixed. After 40
// steps the point has moved about 0.3 (10h): the flux out of a box around its node is the
// strength, and out of a box around where it started nothing; D.u = s at every step.
TEST(Follow, ASourceMovesWithItsFiberPoint) {
  simulation s = simulation::from_text(ff::test::following_scene("paper"), "follow.toml", {}, {});
  const int start[3] = {10, 21, 21};  // point 15 of fiber 1 at (0.3, 0.65, 0.65): its node
  double max_div = 0;
  for (int i = 0; i < 40; ++i) max_div = std::max(max_div, s.step(1).at("max_div"));
  const std::vector<double> x = s.points();
  const std::size_t q = 3 * (60 + 15);  // fiber 1's point 15
  const int now[3] = {int(std::lround(x[q] * 32)), int(std::lround(x[q + 1] * 32)),
                      int(std::lround(x[q + 2] * 32))};
  std::printf("the point moved from (0.3, 0.65, 0.65) to (%.4f, %.4f, %.4f)\n", x[q], x[q + 1],
              x[q + 2]);
  ASSERT_GT(x[q] - 0.3, 8.0 / 32);  // far enough for the boxes not to meet
  EXPECT_NEAR(box_flux(s, now, 4), 0.01, 1e-12);
  EXPECT_NEAR(box_flux(s, start, 3), 0.0, 1e-12);
  EXPECT_LT(max_div, 1e-10);  // max |D.u - s|
}

// With an offset the source stays that far from its point: 8h below it in y, after the point
// has moved 10h in x the strength leaves a box about the offset node, and none a box about the
// point's own node.
TEST(Follow, AnOffsetSourceKeepsItsOffsetFromThePoint) {
  const std::string off = "offset = [0.0, -0.25, 0.0]\n";
  simulation s = simulation::from_text(ff::test::following_scene("paper", off), "f.toml", {}, {});
  s.step(40);
  const std::vector<double> x = s.points();
  const std::size_t q = 3 * (60 + 15);  // fiber 1's point 15
  const int at[3] = {int(std::lround(x[q] * 32)), int(std::lround(x[q + 1] * 32)),
                     int(std::lround(x[q + 2] * 32))};
  const int below[3] = {at[0], at[1] - 8, at[2]};
  ASSERT_GT(x[q] - 0.3, 8.0 / 32);
  EXPECT_NEAR(box_flux(s, below, 3), 0.01, 1e-12);
  EXPECT_NEAR(box_flux(s, at, 3), 0.0, 1e-12);
}

// A checkpoint of a following source restarts to the uninterrupted run: its first row (before
// any step) sees the support where the last projection had it (the checkpoint's; at the
// point's X^n, a step's move away, D.u - s would be of the order of Q / h^3), so D.u = s; the
// sources' power needs p, which a checkpoint does not hold: NaN, not a number of another state.
// 10 steps on, the uninterrupted state.
TEST(Follow, ACheckpointRestartsToTheUninterruptedStateAndItsFirstRow) {
  const std::string ck = (std::filesystem::temp_directory_path() / "ff_follow_restart.ck").string();
  simulation a = simulation::from_text(ff::test::following_scene("paper"), "follow.toml", {}, {});
  a.step(10);
  const std::map<std::string, double> row = a.diagnostics();
  a.checkpoint(ck);
  a.step(10);
  simulation b = simulation::restart(ck);
  const std::map<std::string, double> first = b.diagnostics();
  EXPECT_LT(first.at("max_div"), 1e-10);  // max |D.u - s|
  EXPECT_TRUE(std::isnan(first.at("source_power")));
  EXPECT_TRUE(std::isfinite(row.at("source_power")));
  b.step(10);
  EXPECT_EQ(b.state_checksum(), a.state_checksum());
  std::filesystem::remove(ck);
}

}  // namespace
