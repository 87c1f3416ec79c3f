// Contractile, open and tethered fibers in the solver (issue 11), each against an independent
// truth: a straight tethered fiber at rest (the end tethers' offsets balance the tension, by
// hand), a slowly contracting ring against its quasi-static radius, a plucked fiber's energy
// (elastic and tether energies summed by the test), the full-plane flux against the momentum
// the forces gave the fluid, Newton over a beat, and threads and restart bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_util.hpp"
#include "solver/api/simulation.hpp"

namespace {

using ff::simulation;

// An open fiber of np points along x from x0 to x1 on y = z = 1/2 (z displaced by pluck sin).
std::string straight_fiber(int np, double x0, double x1, double pluck) {
  std::ostringstream os;
  os.precision(17);
  os << "points = [";
  for (int k = 0; k < np; ++k) {
    const double s = double(k) / (np - 1);
    os << (k ? ", " : "") << "[" << x0 + s * (x1 - x0) << ", 0.5, "
       << 0.5 + pluck * std::sin(M_PI * s) << "]";
  }
  return os.str() + "]\n";
}

const char* law16 =
    "scene = \"fibers\"\ngrid = 16\n[[fibers]]\nclosed = false\nlaw = \"slack\"\n"
    "rest_length = 0.8\nstiffness = 10.0\nspacing = 0.03125\n";

// Tension sigma(1) = 10 (0.2)^2 pulls each end inward with force density sigma / ds; a tether
// of stiffness kappa holds it where kappa |X - Y| = sigma / ds: anchors offset outward by that.
std::string at_rest_scene(double delta) {
  std::ostringstream os;
  os.precision(17);
  os << law16 << straight_fiber(17, 0.25, 0.75, 0) << "[[tethers]]\npoints = [0]\n"
     << "stiffness = 10000.0\noffset = [" << -delta << ", 0.0, 0.0]\n[[tethers]]\n"
     << "points = [16]\nstiffness = 10000.0\noffset = [" << delta << ", 0.0, 0.0]\n";
  return os.str();
}

double max_move(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

TEST(HeartRun, StraightTetheredFiberUnderTensionStaysAtRest) {
  const double ds = 0.5 / 16, delta = 10 * 0.2 * 0.2 / ds / 10000;
  simulation s = simulation::from_text(at_rest_scene(delta), "rest.toml", {}, {});
  const std::vector<double> x0 = s.points();
  s.step(100);
  EXPECT_LT(max_move(s.points(), x0), 1e-13);
  EXPECT_LT(s.diagnostics()["kinetic_energy"], 1e-26);
  const std::vector<double> f = s.forces();  // no force leaks out: sum f* = 0, each end's too
  double sum[3] = {0, 0, 0};
  for (size_t i = 0; i < f.size(); ++i) sum[i % 3] += f[i];
  for (double v : sum) EXPECT_LT(std::abs(v), 1e-11);
  EXPECT_LT(std::abs(f[0]), 1e-9);
  // the truth has teeth: anchors at X(0) leave the tension unbalanced and the ends move
  simulation moved = simulation::from_text(at_rest_scene(0), "moved.toml", {}, {});
  moved.step(100);
  EXPECT_GT(max_move(moved.points(), x0), 0.5 * delta);
}

// A ring (slack law, rest stretch 1: no tension at rest) whose activation ramps slowly from 0
// to 1 over t = 1 with rest_shortening 0.2 contracts to radius R0 (1 - 0.2 a): quasi-statically,
// where its tension vanishes.
TEST(HeartRun, SlowlyContractingRingFollowsItsRestLength) {
  std::ostringstream os;
  os.precision(17);
  os << "scene = \"fibers\"\ngrid = 16\n[[fibers]]\nlaw = \"slack\"\nrest_length = 1.0\n"
     << "stiffness = 4000.0\nspacing = 0.03125\npoints = [";
  const int np = 40;
  const double R0 = 0.2;
  for (int k = 0; k < np; ++k)
    os << (k ? ", " : "") << "[" << 0.5 + R0 * std::cos(2 * M_PI * k / np) << ", "
       << 0.5 + R0 * std::sin(2 * M_PI * k / np) << ", 0.5]";
  os << "]\n[fibers.activation]\ntable = [[0.0, 0.0], [1.0, 1.0]]\nrest_shortening = 0.2\n";
  simulation s = simulation::from_text(os.str(), "ring.toml", {}, {});
  const auto radius = [&] {
    const std::vector<double> p = s.points();
    double r = 0;
    for (size_t i = 0; i < p.size(); i += 3) r += std::hypot(p[i] - 0.5, p[i + 1] - 0.5);
    return r / (p.size() / 3);
  };
  for (double t : {0.5, 1.0, 1.25}) {
    s.step(int(std::lround(t / s.scene_of().dt_or_default())) - s.steps_done());
    const double a = std::min(1.0, t), want = R0 * (1 - 0.2 * a);
    EXPECT_NEAR(radius(), want, 0.02 * want) << "t = " << t;
  }
}

// A ring of 40 points, radius 0.2 about (1/2, 1/2, 1/2) in z = 1/2, dq 1/32, its tension 5 (an
// activation held at 1, active tension k_a t^2 = 5 at rest stretch 1).
std::string active_ring() {
  std::ostringstream os;
  os.precision(17);
  os << "scene = \"fibers\"\ngrid = 16\n[[fibers]]\nlaw = \"slack\"\nrest_length = 1.0\n"
     << "stiffness = 10.0\nspacing = 0.03125\npoints = [";
  for (int k = 0; k < 40; ++k)
    os << (k ? ", " : "") << "[" << 0.5 + 0.2 * std::cos(2 * M_PI * k / 40) << ", "
       << 0.5 + 0.2 * std::sin(2 * M_PI * k / 40) << ", 0.5]";
  return os.str() + "]\n[fibers.activation]\ntable = [[0.0, 1.0]]\nactive_stiffness = 5.0\n";
}

// The law at t = 0 already (frame 0, tensions before a step) and after torus.relax_time (the
// relaxation is passive, the run then contractile): an activation held at 1 with an active
// tension k_a t^2 on a tension-free ring (rest stretch 1) gives tension k_a t^2 = k_a.
TEST(HeartRun, ActivationActsFromTheStartAndAfterARelaxation) {
  simulation ring = simulation::from_text(active_ring(), "ring.toml", {}, {});
  for (double t : ring.tensions()) EXPECT_NEAR(t, 5.0, 1e-9);
  const std::string act = "torus.activation.table=[[0.0, 1.0]]";
  simulation passive = simulation::from_file(std::string(FF_SOURCE_DIR) + "/scenes/torus.toml",
                                             {"grid=16", "torus.relax_time=0.004"}, {});
  simulation active = simulation::from_file(
      std::string(FF_SOURCE_DIR) + "/scenes/torus.toml",
      {"grid=16", "torus.relax_time=0.004", act, "torus.activation.active_stiffness=100"}, {});
  const std::vector<double> tp = passive.tensions(), ta = active.tensions();
  ASSERT_EQ(tp.size(), ta.size());
  EXPECT_EQ(passive.points(), active.points());  // the same passive relaxation
  for (size_t i = 0; i < tp.size(); i += 97) EXPECT_GT(ta[i], tp[i] + 50);
}

// A point's force is its density times its weight dq ds: on the ring, each point's is the
// resultant of its two links' tensions T dq, 2 T dq sin(pi / 40) inward (T the tension after
// a step of 1e-6: Newton's points, where f* is, are that step's), and the weights sum to dq
// times the polygon's perimeter.
TEST(HeartRun, APointsForceIsItsForceDensityTimesItsWeight) {
  simulation ring = simulation::from_text(active_ring(), "ring.toml", {"dt=1e-6"}, {});
  ring.step(1);
  const std::vector<double> x = ring.points(), f = ring.forces(), w = ring.weights();
  const std::vector<double> T = ring.tensions();
  ASSERT_EQ(w.size(), 40u);
  const double dq = 0.03125;
  double sum = 0;
  for (size_t k = 0; k < w.size(); ++k) {
    const double rx = x[3 * k] - 0.5, ry = x[3 * k + 1] - 0.5, r = std::hypot(rx, ry);
    const double inward = -(f[3 * k] * rx + f[3 * k + 1] * ry) / r * w[k];
    const double want = 2 * T[k] * dq * std::sin(M_PI / 40);
    EXPECT_NEAR(inward / want, 1.0, 1e-6) << k;
    sum += w[k];
  }
  EXPECT_NEAR(sum, dq * 40 * 2 * 0.2 * std::sin(M_PI / 40), 1e-12);
}

// Elastic energy sum over links of E(|dX|/ds) ds dq, E(t) = k (t - t0)^3 / 3 (t > t0), plus the
// tethers' kappa |X - Y|^2 / 2 ds dq, from the points alone.
double fiber_energy(const std::vector<double>& p, const std::vector<double>& y0, double ds,
                    double dq, double k, double t0, double kappa) {
  double e = 0;
  const size_t n = p.size() / 3;
  for (size_t i = 0; i + 1 < n; ++i) {
    const double t = std::hypot(p[3 * i + 3] - p[3 * i], p[3 * i + 4] - p[3 * i + 1],
                                p[3 * i + 5] - p[3 * i + 2]) /
                     ds;
    if (t > t0) e += k * std::pow(t - t0, 3) / 3 * ds * dq;
  }
  for (size_t i : {size_t(0), n - 1})
    for (int c = 0; c < 3; ++c)
      e += 0.5 * kappa * std::pow(p[3 * i + c] - y0[3 * i + c], 2) * ds * dq;
  return e;
}

// scenes/tethered_fiber.toml plucked: its total energy (kinetic + elastic + tethers) falls, and
// no step raises it by more than 1e-3 of its start.
TEST(HeartRun, PluckedTetheredFibersEnergyFalls) {
  const std::string scene = std::string(FF_SOURCE_DIR) + "/scenes/tethered_fiber.toml";
  simulation s = simulation::from_file(scene, {"steps=120"}, {});
  const std::vector<double> y0 = s.points();
  double L = 0;
  const size_t n = y0.size() / 3;
  for (size_t i = 0; i + 1 < n; ++i)
    L += std::hypot(y0[3 * i + 3] - y0[3 * i], y0[3 * i + 4] - y0[3 * i + 1],
                    y0[3 * i + 5] - y0[3 * i + 2]);
  const double ds = L / (n - 1);
  const auto total = [&] {
    return s.diagnostics()["kinetic_energy"] +
           fiber_energy(s.points(), y0, ds, 0.015625, 50.0, 0.8, 1e5);
  };
  const double e0 = total();
  double prev = e0, worst = 0;
  for (int i = 0; i < 120; ++i) {
    s.step(1);
    const double e = total();
    worst = std::max(worst, (e - prev) / e0);
    prev = e;
  }
  EXPECT_LT(worst, 1e-3);
  EXPECT_LT(prev, 0.99 * e0);  // 4.6% lost in 120 steps
}

// The full-plane flux through x = const: L^2 times the mean velocity plus the x-Nyquist mode
// (the only other mode a discretely divergence-free field's plane sum sees, of alternating sign):
// two neighbouring planes average to the mean, which only the net force changes: after n steps
// dt sum_n sum_k f*_k dq ds / rho (tethers pulling the fiber along x push the fluid).
TEST(HeartRun, FullPlaneFluxIsTheMomentumTheForcesGave) {
  double momentum = 0, mean = 0;
  const auto flux_of = [&](double at, const char* window) {
    std::ostringstream os;
    os.precision(17);
    os << law16 << straight_fiber(17, 0.25, 0.75, 0.01)
       << "[[tethers]]\nstiffness = 50.0\noffset = [0.01, 0.0, 0.0]\n"
       << "[flux]\nnormal = \"x\"\nat = " << at << "\n"
       << window;
    simulation s = simulation::from_text(os.str(), "flux.toml", {}, {});
    const double dt = s.scene_of().dt_or_default(), dq = 0.03125;
    double L = 0;
    const std::vector<double> x = s.points();
    for (size_t i = 0; i + 5 < x.size(); i += 3)
      L += std::hypot(x[i + 3] - x[i], x[i + 4] - x[i + 1], x[i + 5] - x[i + 2]);
    momentum = 0;
    for (int n = 0; n < 6; ++n) {
      s.step(1);
      const std::vector<double> f = s.forces();
      for (size_t i = 0; i < f.size(); i += 3) momentum += dt * f[i] * dq * (L / 16);
    }
    const ff::lattice_array u = s.field(0);
    const double* ux = static_cast<const double*>(u.data);
    mean = 0;
    for (int k = 0; k < u.n; ++k)
      for (int j = 0; j < u.n; ++j)
        for (int i = 0; i < u.n; ++i) mean += ux[k * u.sz + j * u.sy + i];
    mean /= double(u.n) * u.n * u.n;
    return s.diagnostics()["flux"];
  };
  const double f5 = flux_of(5 / 16.0, ""), f6 = flux_of(6 / 16.0, "");
  EXPECT_GT(std::abs(momentum), 1e-4);
  EXPECT_NEAR(0.5 * (f5 + f6), mean, 1e-12 * std::abs(mean));
  EXPECT_NEAR(mean, momentum, 1e-6 * std::abs(momentum));
  EXPECT_GT(std::abs(f5 - f6), 1e-9 * std::abs(mean));  // the Nyquist mode is there
  // windows are half-open: two halves of the plane add up to it, no row counted twice
  const double lo = flux_of(5 / 16.0, "window = [0.0, 0.5, 0.0, 1.0]\n");
  const double hi = flux_of(5 / 16.0, "window = [0.5, 1.0, 0.0, 1.0]\n");
  EXPECT_NEAR(lo + hi, f5, 1e-12 * std::abs(f5));
  EXPECT_GT(std::abs(lo - f5), 1e-3 * std::abs(f5));
}

// The pump (open ends of nothing, but contractile lanes at 48 phases and tethers at every point)
// with --kernels ref and simd: the fiber positions agree to round-off after 12 steps at 16^3.
TEST(HeartRun, PumpSimdMatchesRef) {
  const std::string pump = std::string(FF_SOURCE_DIR) + "/scenes/pump.toml";
  simulation ref = simulation::from_file(pump, {"grid=16"}, {"double", "ref", 1});
  simulation vec = simulation::from_file(pump, {"grid=16"}, {"double", "simd", 1});
  const std::vector<double> x0 = ref.points();
  ref.step(12), vec.step(12);
  EXPECT_GT(max_move(ref.points(), x0), 1e-4);  // the rings moved
  EXPECT_LT(max_move(ref.points(), vec.points()), 1e-12);
}

// scenes/pump.toml at 16^3: 1 and 2 threads and both schedules give the same bits, and a restart
// mid-beat (the activation's and tethers' time restored) continues bit for bit; Newton converges
// over a beat of scenes/beating_torus.toml at 32^3 (every row's iterations within max_iter).
TEST(HeartRun, PumpThreadsRestartAndABeatsNewton) {
  const fs::path d = scratch("heart_pump");
  const std::string pump = std::string(FF_SOURCE_DIR) + "/scenes/pump.toml --set grid=16 --quiet";
  std::string sum[2];
  for (int t = 1; t <= 2; ++t) {
    const fs::path o = d / ("t" + std::to_string(t));
    const result r =
        run(pump + " --steps 24 --threads " + std::to_string(t) + " --out " + o.string(), d);
    ASSERT_EQ(r.status, 0) << r.err;
    sum[t - 1] = summary(o)["state_checksum"];
  }
  EXPECT_EQ(sum[0], sum[1]);
  const fs::path st = d / "streamed";  // the streamed schedule: the same arithmetic
  ASSERT_EQ(run(pump + " --steps 24 --schedule streamed --out " + st.string(), d).status, 0);
  EXPECT_EQ(summary(st)["state_checksum"], sum[0]);
  const fs::path h = d / "half", re = d / "re";
  ASSERT_EQ(run(pump + " --steps 12 --checkpoint-every 12 --out " + h.string(), d).status, 0);
  const result r = run(
      "--restart " + (h / "checkpoint_12.ck").string() + " --steps 12 --quiet --out " + re.string(),
      d);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(summary(re)["state_checksum"], sum[0]);

  const fs::path b = d / "beat";
  const std::string beat = std::string(FF_SOURCE_DIR) +
                           "/scenes/beating_torus.toml --set grid=32 --steps 64 "
                           "--set torus.activation.rest_shortening=0.05 --quiet --out " +
                           b.string();
  ASSERT_EQ(run(beat, d).status, 0);
  std::ifstream csv(b / "diagnostics.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_NE(line.find(",flux_z"), std::string::npos);
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 65);
  EXPECT_LE(summary(b)["newton_iterations_max"].get<int>(), 30);
}

}  // namespace
