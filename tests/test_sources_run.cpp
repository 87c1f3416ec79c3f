// [[sources]] in runs, against truths the code does not compute: the velocity a source-sink pair
// drives is the periodic point source's potential flow (Ewald's sums); a chamber filled by a
// source gains the volume the source gives (within the interaction's leak); Laplace's law for
// the chamber's pressure, across a tube and across a sphere that a source holds inflated; the
// ventricle's energy over a beat (the fibers' work against the fluid's energy, dissipation and
// the ports' power).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "solver/api/simulation.hpp"
#include "tests/cli_util.hpp"

namespace {

using ff::simulation;
// The long runs on one thread: ctest -j2 runs two tests at once, and OpenMP's waiting threads
// would make them share the cores.
const ff::simulation_options one_thread{"double", "simd", 1};

// The gradient of the unit box's periodic Green's function, -lap G = delta - 1, at r (Ewald:
// the images' erfc part within 2 boxes, the spectrum's up to |m| = 8, alpha = 5; both parts'
// tails below 1e-10): g = grad G.
void ewald_grad(const double r[3], double g[3]) {
  const double a = 5.0;
  g[0] = g[1] = g[2] = 0;
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j)
      for (int k = -2; k <= 2; ++k) {
        const double x[3] = {r[0] + i, r[1] + j, r[2] + k};
        const double d = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
        // d/dd [erfc(a d) / (4 pi d)] / d
        const double f =
            -(std::erfc(a * d) / d + 2 * a / std::sqrt(M_PI) * std::exp(-a * a * d * d)) /
            (4 * M_PI * d * d);
        for (int c = 0; c < 3; ++c) g[c] += f * x[c];
      }
  for (int i = -8; i <= 8; ++i)
    for (int j = -8; j <= 8; ++j)
      for (int k = -8; k <= 8; ++k) {
        if (i == 0 && j == 0 && k == 0) continue;
        const double q[3] = {2 * M_PI * i, 2 * M_PI * j, 2 * M_PI * k};
        const double q2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2];
        const double f =
            -std::exp(-q2 / (4 * a * a)) / q2 * std::sin(q[0] * r[0] + q[1] * r[1] + q[2] * r[2]);
        for (int c = 0; c < 3; ++c) g[c] += f * q[c];
      }
}

// The largest error of the lattice's velocity after one step from rest (a pure potential flow:
// u = -(dt / rho) G p, D.u = s) against Q (grad G(x - b) - grad G(x - a)), the periodic flow of
// point sources Q at a and -Q at b, at probes 4h or more from the sources at 32^3 (between them,
// around them and across the box's faces), relative to the largest |u| probed. a and b are
// nodes at every n probed (off the nodes the error also falls as h^2, but unevenly: the wide
// stencil's 8 parity sub-lattices each see their share of the support, centred by the node's
// fraction, so that 0.3 has 6% at 128^3 on the axis where 0.3125 has 2.5%).
double pair_flow_error(int n) {
  const double Q = 0.02, a[3] = {0.3125, 0.5, 0.5}, b[3] = {0.6875, 0.5, 0.5};
  std::ostringstream os;
  os << "scene = \"fibers\"\ngrid = " << n
     << "\n[fluid]\nmu = 0.1\n[[sources]]\nposition = [0.3125, "
     << "0.5, 0.5]\nstrength = " << Q
     << "\n[[sources]]\nposition = [0.6875, 0.5, 0.5]\nstrength = " << -Q << "\n";
  simulation s = simulation::from_text(os.str(), "pair.toml", {}, {});
  s.step(1);
  const ff::lattice_array f[3] = {s.field(0), s.field(1), s.field(2)};
  const int probes[][3] = {{14, 16, 16}, {16, 16, 16}, {18, 16, 16}, {16, 20, 16}, {16, 16, 10},
                           {10, 20, 16}, {0, 16, 16},  {30, 14, 18}, {22, 22, 22}, {4, 1, 31}};
  double umax = 0, err = 0;
  for (const auto& p32 : probes) {
    int p[3];
    double ra[3], rb[3], ga[3], gb[3];
    for (int c = 0; c < 3; ++c) {
      p[c] = p32[c] * n / 32;
      ra[c] = p32[c] / 32.0 - a[c], rb[c] = p32[c] / 32.0 - b[c];
    }
    ewald_grad(ra, ga), ewald_grad(rb, gb);
    for (int c = 0; c < 3; ++c) {
      const double u =
          static_cast<const double*>(f[c].data)[p[2] * f[c].sz + p[1] * f[c].sy + p[0]];
      const double exact = Q * (gb[c] - ga[c]);
      umax = std::max(umax, std::abs(exact)), err = std::max(err, std::abs(u - exact));
    }
  }
  std::printf("%d^3: max error %.3e of max |u| %.3e (%.3f%%)\n", n, err, umax, 100 * err / umax);
  return err / umax;
}

// Second order: the error falls 3x or more per halving of h, and is under 3% at 128^3.
TEST(PairFlow, TheVelocityIsThePeriodicPointSourcesPotentialFlow) {
  const double e32 = pair_flow_error(32), e64 = pair_flow_error(64), e128 = pair_flow_error(128);
  std::printf("ratios %.2f %.2f\n", e32 / e64, e64 / e128);
  EXPECT_GT(e32 / e64, 3.0);
  EXPECT_GT(e64 / e128, 3.0);
  EXPECT_LT(e128, 0.03);
}

// A sphere of rings (the chamber) filled by a source inside whose return is outside: the
// chamber's volume grows by Q t, within 1% of it (the interaction's leak through the wall).
class Filling : public ::testing::TestWithParam<const char*> {};
INSTANTIATE_TEST_SUITE_P(Interaction, Filling, ::testing::Values("paper", "divfree"));
TEST_P(Filling, TheChamberGainsTheVolumeTheSourceGives) {
  std::ostringstream os;
  os.precision(17);
  os << "scene = \"fibers\"\ngrid = 32\ninteraction = \"" << GetParam() << "\"\n"
     << "[chamber]\nfibers = 0\n[[fibers]]\nlaw = \"slack\"\nrest_length = 1.0\nstiffness = 1.0\n"
     << "spacing = 0.02\n"
     << "points = [";
  std::ostringstream ids;
  const int rings = 24;
  bool first = true;
  for (int i = 0; i < rings; ++i) {
    const double th = 0.15 + (M_PI - 0.3) * i / (rings - 1), r = 0.2 * std::sin(th);
    const int np = std::max(8, int(std::lround(2 * M_PI * r * 64)));
    for (int k = 0; k < np; ++k, first = false) {
      const double p = 2 * M_PI * k / np;
      os << (first ? "" : ", ") << "[" << 0.5 + r * std::cos(p) << ", " << 0.5 + r * std::sin(p)
         << ", " << 0.5 - 0.2 * std::cos(th) << "]";
      ids << (first ? "" : ", ") << i;
    }
  }
  os << "]\nfiber = [" << ids.str() << "]\n[[sources]]\nposition = [0.5, 0.5, 0.5]\n"
     << "return_position = [0.0, 0.0, 0.0]\nradius = 0.0625\nstrength = 0.02\n";
  simulation s = simulation::from_text(os.str(), "fill.toml", {}, {});
  const double v0 = s.diagnostics().at("chamber_volume");
  const auto d = s.step(100);
  const double gained = d.at("chamber_volume") - v0, given = 0.02 * s.time();
  std::printf("%s: the chamber gained %.6g of %.6g (%.3f%%)\n", GetParam(), gained, given,
              100 * (gained / given - 1));
  EXPECT_NEAR(gained / given, 1.0, 0.01);
}

// Laplace's law for the chamber's pressure: a tube of radius r through the periodic box (rings
// of the linear law, sigma = k t = k at the start, a [chamber] from the first ring to the last),
// one step from rest at a small dt (the load all pressure): chamber_pressure, the mean over the
// nodes inside, against the box's zero mean gives the jump p_in - p_out = p_in / (1 - f), f the
// tube's share of the box; it is k / r within 5%, for both interactions (divfree: the fluid's
// pressure, the solve's plus the fibers' load potential).
class ChamberLaplace : public ::testing::TestWithParam<const char*> {};
INSTANTIATE_TEST_SUITE_P(Interaction, ChamberLaplace, ::testing::Values("paper", "divfree"));
TEST_P(ChamberLaplace, ItsPressureIsTensionOverRadiusAcrossATube) {
  const double r = 0.25, k = 1.0;
  const int rings = 64, np = 80;
  std::ostringstream os, ids;
  os.precision(17);
  os << "scene = \"fibers\"\ngrid = 32\ninteraction = \"" << GetParam() << "\"\n[fluid]\nmu = 0.1\n"
     << "[chamber]\nfibers = 0\n[[fibers]]\nlaw = \"linear\"\nstiffness = " << k
     << "\nspacing = " << 1.0 / rings << "\npoints = [";
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < np; ++i) {
      const double th = 2 * M_PI * i / np;
      os << (i + j ? ", " : "") << "[" << 0.5 + r * std::cos(th) << ", " << 0.5 + r * std::sin(th)
         << ", " << (j + 0.5) / rings << "]";
      ids << (i + j ? ", " : "") << j;
    }
  os << "]\nfiber = [" << ids.str() << "]\n";
  simulation s = simulation::from_text(os.str(), "tube.toml", {"dt=0.0001"}, {});
  const auto d = s.step(1);
  const double f = d.at("chamber_volume"), jump = d.at("chamber_pressure") / (1 - f);
  std::printf("%s: tube volume %.5f (pi r^2 %.5f), jump / (k / r) = %.4f\n", GetParam(), f,
              M_PI * r * r * (rings - 1.0) / rings, jump / (k / r));
  EXPECT_NEAR(jump / (k / r), 1.0, 0.05);
}

// A sphere of M great circles of radius r0 about the box's centre (their normals a Fibonacci
// set on the half sphere: the fibers' directions close to isotropic), each np points, one
// [[fibers]] table of the slack law, dq = 2 r0 / M (so that fiber length per area times dq is
// 1 at r0).
std::string great_circles(double r0, int M, int np, double k, double t0) {
  std::ostringstream os, ids;
  os.precision(17);
  os << "[[fibers]]\nlaw = \"slack\"\nstiffness = " << k << "\nrest_length = " << t0
     << "\nspacing = " << 2 * r0 / M << "\npoints = [";
  for (int f = 0; f < M; ++f) {
    const double z = (f + 0.5) / M, ph = f * M_PI * (3 - std::sqrt(5.0)), s = std::sqrt(1 - z * z);
    const double n[3] = {s * std::cos(ph), s * std::sin(ph), z};
    double e1[3] = {-n[1], n[0], 0};  // n x z-hat's direction, then e2 = n x e1
    const double l = std::hypot(e1[0], e1[1]);
    e1[0] /= l, e1[1] /= l;
    const double e2[3] = {n[1] * e1[2] - n[2] * e1[1], n[2] * e1[0] - n[0] * e1[2],
                          n[0] * e1[1] - n[1] * e1[0]};
    for (int i = 0; i < np; ++i) {
      const double th = 2 * M_PI * i / np, c = std::cos(th), sn = std::sin(th);
      os << (f + i ? ", " : "") << "[";
      for (int d = 0; d < 3; ++d) os << (d ? ", " : "") << 0.5 + r0 * (c * e1[d] + sn * e2[d]);
      os << "]";
      ids << (f + i ? ", " : "") << f;
    }
  }
  os << "]\nfiber = [" << ids.str() << "]\n";
  return os.str();
}

// The mean pressure over the nodes 2h or more inside a sphere of radius r about the centre, and
// over those 2h or more outside it and 0.25 or more from the returns at (0, 0, 0) and (0, .5, .5).
void inside_outside(simulation& s, double r, double& in, double& out) {
  const ff::lattice_array p = s.field(3);
  const int n = p.n;
  const double h = 1.0 / n;
  auto dist = [](double x, double y, double z, double a, double b, double c) {
    const double dx = std::remainder(x - a, 1.0), dy = std::remainder(y - b, 1.0),
                 dz = std::remainder(z - c, 1.0);
    return std::sqrt(dx * dx + dy * dy + dz * dz);
  };
  in = out = 0;
  int nin = 0, nout = 0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double x = i * h, y = j * h, z = k * h, dc = dist(x, y, z, 0.5, 0.5, 0.5);
        const double v = static_cast<const double*>(p.data)[k * p.sz + j * p.sy + i];
        if (dc < r - 2 * h) in += v, ++nin;
        if (dc > r + 2 * h && dist(x, y, z, 0, 0, 0) > 0.25 && dist(x, y, z, 0, 0.5, 0.5) > 0.25)
          out += v, ++nout;
      }
  in /= nin, out /= nout;
}

// Laplace's law for a sphere that a source holds inflated: 48 great circles (slack law,
// prestressed at r0 = 0.25, the net's mean spacing 0.67h at 32^3) about a source inside tied
// to a reservoir of pressure p_res through a resistance and an ideal valve, its return outside;
// an outflow port into a windkessel whose pressure is far above the chamber's (its valve shut:
// no outflow). The sphere fills until the fluid inside is p_res above the fluid its return takes
// from (outside): the reservoir's pressure is against its return's. Then the inflow is the wall's
// leak (3.6% of its peak the paper's at t = 4.7, 1.8% divfree's at 3.9), and the pressure jump,
// inside (2h or more inside the wall) against outside (2h or more outside, away from the returns'
// supports), has settled (changed by 0.27% and 0.49% over the last quarter of the run) to the
// membrane's 2 T / r = sigma dq M / (2 r^2) at the radius reached (T = sigma dq lambda / 2,
// lambda = M / (2 r) the fibers' length per area), sigma = k (t - t0)^2 the law at t = r / r0, r
// the points' mean distance from the centre; within 1% (measured: 0.32%, 0.44%), and to p_res
// within 1% (0.85%, 0.38%: the leak's flow through the source's resistance and support).
double mean_radius(const std::vector<double>& x) {  // the points' mean distance from the centre
  double r = 0;
  for (std::size_t q = 0; q < x.size(); q += 3)
    r += std::sqrt(std::pow(x[q] - 0.5, 2) + std::pow(x[q + 1] - 0.5, 2) +
                   std::pow(x[q + 2] - 0.5, 2));
  return r / (x.size() / 3.0);
}
class SphereLaplace : public ::testing::TestWithParam<const char*> {};
INSTANTIATE_TEST_SUITE_P(Interaction, SphereLaplace, ::testing::Values("paper", "divfree"));
TEST_P(SphereLaplace, ASourceHoldsASphereAtItsReservoirsPressure) {
  const double r0 = 0.25, k = 10, t0 = 0.8, p_res = 2.0;
  const int M = 48;
  std::ostringstream os;
  os << "scene = \"fibers\"\ngrid = 32\ninteraction = \"" << GetParam() << "\"\n"
     << great_circles(r0, M, 100, k, t0)
     << "[[sources]]\nposition = [0.5, 0.5, 0.5]\nreturn_position = [0.0, 0.0, 0.0]\nradius = "
     << "0.125\nresistance = 1.0\npressure = " << p_res << "\nvalve = true\n[[sources]]\n"
     << "position = [0.5, 0.5, 0.55]\nreturn_position = [0.0, 0.5, 0.5]\nradius = 0.125\n"
     << "resistance = 1.0\nwindkessel = [1.0, 1.0, 100.0]\nwindkessel_pressure = 50.0\n"
     << "valve = true\n";
  simulation s = simulation::from_text(os.str(), "sphere.toml", {}, one_thread);
  double peak = 0, r_late = 0, in, out, jump_late = 0;
  std::map<std::string, double> d;
  const int chunks = std::string(GetParam()) == "divfree" ? 40 : 48;
  for (int i = 0; i < chunks; ++i) {
    d = s.step(100), peak = std::max(peak, d.at("inflow"));
    if (i != chunks * 3 / 4 - 1) continue;
    r_late = mean_radius(s.points());
    inside_outside(s, r_late, in, out);
    jump_late = in - out;
  }
  const double r = mean_radius(s.points());
  inside_outside(s, r, in, out);
  const double t = r / r0, sigma = k * (t - t0) * (t - t0);
  const double laplace = sigma * (2 * r0 / M) * M / (2 * r * r);
  std::printf(
      "%s: r %.5f (r0 %.2f), inflow %.3e of %.3e at its peak, jump %.5f (%+.3f%% over the last "
      "quarter) against 2T/r %.5f (%+.3f%%) and p_res %.2f\n",
      GetParam(), r, r0, d.at("inflow"), peak, in - out, 100 * ((in - out) / jump_late - 1),
      laplace, 100 * ((in - out) / laplace - 1), p_res);
  EXPECT_GT(r, 1.02 * r0);                                // it filled
  EXPECT_LT(std::abs((in - out) / jump_late - 1), 0.01);  // and its jump settled (to 1%)
  EXPECT_EQ(d.at("outflow"), 0.0);
  EXPECT_NEAR((in - out) / laplace, 1.0, 0.01);
  EXPECT_NEAR((in - out) / p_res, 1.0, 0.01);
}

// The energy of each beat (of `beats`, at grid^3, dt the paper's / refine): the fibers' work
// on the fluid, -(the change of elastic_energy) plus the integral of active_power (the
// activation's dE/dt at fixed positions), against the change of kinetic_energy plus the
// integral of dissipation plus the power the fluid gives the ports (minus source_power: at the
// sources and their returns, S^-1 p + rho |u|^2 / 2 times the rate); the trapezoid rule over
// every step. And the work the steps' forces did, W = sum over steps and points of
// f* dq ds . (X^n+1 - X^n). The ventricle, the paper's interaction and coupling. Per beat:
// fluid / work - 1 and W / work - 1.
struct beat_energy {
  double fluid, delivered;
};
std::vector<beat_energy> power_mismatch(int grid, int beats, int refine) {
  const std::string v = std::string(FF_SOURCE_DIR) + "/scenes/ventricle.toml";
  const double dt = ff::scene::paper_dt(grid) / refine;
  std::ostringstream set;
  set.precision(17);
  set << "dt=" << dt;
  simulation s = simulation::from_file(v, {"grid=" + std::to_string(grid), set.str()}, one_thread);
  auto d = s.diagnostics();
  const std::vector<double> w = s.weights();
  std::vector<beat_energy> out;
  for (int beat = 0; beat < beats; ++beat) {
    const double e0 = d.at("elastic_energy"), k0 = d.at("kinetic_energy");
    double work = 0, loss = 0, W = 0;
    for (int i = 0; i < int(std::lround(0.25 / dt)); ++i) {
      const std::vector<double> x0 = s.points();
      const auto n = s.step(1);
      const std::vector<double> x1 = s.points(), f = s.forces();
      for (std::size_t q = 0; q < f.size(); ++q) W += f[q] * w[q / 3] * (x1[q] - x0[q]);
      const double h = n.at("t") - d.at("t");
      work += h * (d.at("active_power") + n.at("active_power")) / 2;
      loss += h *
              (d.at("dissipation") + n.at("dissipation") - d.at("source_power") -
               n.at("source_power")) /
              2;
      d = n;
    }
    work -= d.at("elastic_energy") - e0;
    const double fluid = d.at("kinetic_energy") - k0 + loss;
    std::printf(
        "%d^3, dt / %d, beat %d: the fibers' work %.5f, the forces' W %.5f (%+.2f%%), the "
        "fluid's energy, dissipation and ports %.5f (%+.2f%%; %+.2f%% of W)\n",
        grid, refine, beat + 1, work, W, 100 * (W / work - 1), fluid, 100 * (fluid / work - 1),
        100 * (fluid / W - 1));
    out.push_back({fluid / work - 1, W / work - 1});
  }
  return out;
}

// The power balance holds within 2% over the second beat at 64^3 (measured -1.47%; the third
// beat's the same), and its mismatch is the scheme's error: the fluid's ledger falls short of
// the work (the steps dissipate more than mu |grad u|^2), and refining the lattice with the
// paper's dt (4x smaller) shrinks it 1.5x or more (32^3: -3.74%). So does the fibers' part, W
// against the work (f* is Newton's, at X* near X^n+1, not at X^n: -1.25% at 32^3, -0.25% at
// 64^3).
TEST(PowerBalance, TheFibersWorkIsTheFluidsEnergyDissipationAndThePortsPower) {
  const std::vector<beat_energy> a = power_mismatch(64, 2, 1), b = power_mismatch(32, 2, 1);
  EXPECT_LT(std::abs(a[1].fluid), 0.02);
  EXPECT_LT(std::abs(a[1].delivered), 0.02);
  EXPECT_LT(a[1].fluid, 0.0) << "the steps dissipate: the fluid's share falls short";
  EXPECT_LT(b[1].fluid, 0.0);
  EXPECT_GT(b[1].fluid / a[1].fluid, 1.5) << "the second beat at 32^3 and 64^3";
  EXPECT_GT(b[1].delivered / a[1].delivered, 1.5) << "W, the same";
}

// `fiberflow run` of the ventricle for two periods has two beats, the first from t = 0: the run's
// first row, whose pressure no step made (empty, NaN, in the CSV), still starts it with its
// volume.
TEST(Beats, ARunOfTwoPeriodsHasTwoBeatsTheFirstFromTheStart) {
  const fs::path d = scratch("beats_two");
  const std::string v = std::string(FF_SOURCE_DIR) + "/scenes/ventricle.toml --set grid=32 ";
  const result r = run(v + "--steps 512 --threads 1 --quiet --out " + (d / "o").string(), d);
  ASSERT_EQ(r.status, 0) << r.err;  // (the paper's dt at 32^3, 2^-10; the period 0.25)
  const nlohmann::json b = summary(d / "o")["beats"];
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0]["t_start"].get<double>(), 0.0);
  EXPECT_EQ(b[1]["t_end"].get<double>(), 0.5);
  std::ifstream csv(d / "o" / "diagnostics.csv");
  std::vector<std::vector<std::string>> rows(3);
  for (auto& row : rows) {
    std::string line;
    std::getline(csv, line);
    row = csv_cells(line);
  }
  const auto at = std::find(rows[0].begin(), rows[0].end(), "chamber_pressure") - rows[0].begin();
  ASSERT_LT(std::size_t(at), rows[0].size());
  EXPECT_EQ(rows[1][at], "");      // step 0
  EXPECT_NE(rows[2][at], "");      // step 1: its projection's
  EXPECT_NE(rows[1][at - 1], "");  // chamber_volume
}

// A chamber on the streamed schedule, which keeps no pressure: its volume is measured and its
// pressure is NaN (empty) in every row; the run ends 0 (it was a segfault).
TEST(Beats, AChamberOnTheStreamedScheduleHasItsVolumeAndNoPressure) {
  const fs::path d = scratch("chamber_streamed");
  std::ifstream in(std::string(FF_SOURCE_DIR) + "/scenes/ventricle.toml");
  std::stringstream text;
  text << in.rdbuf();
  const std::string all = text.str();
  std::ofstream(d / "v.toml") << all.substr(0, all.find("\n[[sources]]")) << "\n";  // no ports
  for (const char* f : {"ventricle_rings.csv", "ventricle_meridians.csv"})
    fs::copy_file(fs::path(FF_SOURCE_DIR) / "scenes" / f, d / f);
  const result r =
      run((d / "v.toml").string() +
              " --set grid=32 --steps 2 --schedule streamed --threads 1 --quiet --out " +
              (d / "o").string(),
          d);
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream csv(d / "o" / "diagnostics.csv");
  std::string head, row;
  std::getline(csv, head);
  const std::vector<std::string> cols = csv_cells(head);
  const std::size_t v = std::find(cols.begin(), cols.end(), "chamber_volume") - cols.begin();
  ASSERT_LT(v + 1, cols.size());
  for (int i = 0; i < 3 && std::getline(csv, row); ++i) {
    const std::vector<std::string> cell = csv_cells(row);
    ASSERT_EQ(cell.size(), cols.size()) << row;
    EXPECT_NEAR(std::stod(cell[v]), 0.0207, 0.001) << row;  // the chamber's volume at rest
    EXPECT_EQ(cell[v + 1], "") << row;                      // chamber_pressure
  }
}

}  // namespace
