// The torus scene: geometry against the analytic torus, and a short run of the whole method.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "solver/commands/run.hpp"
#include "solver/scene/setup.hpp"

namespace {

double analytic_volume(const ff::torus_spec& t, double r) {  // Pappus: pi R int rho^2 dphi
  const double e = t.amplitude;
  return 2 * M_PI * M_PI * t.major_radius * r * r * (1 + e * e / 2);
}

ff::torus_spec paper_torus() {
  ff::torus_spec t;
  t.minor_radius = std::sqrt(2.0) * t.n * t.major_radius / t.m;
  return t;
}

TEST(Torus, LayerVolumesConvergeToTheAnalyticTorus) {
  const ff::torus_spec t = paper_torus();
  double prev = 1;
  for (int n : {32, 64, 128}) {
    const auto layers = ff::build_torus(t, n);
    ASSERT_EQ(layers.size(), 2u);
    const double radii[2] = {t.minor_radius, t.minor_radius - t.layer_gap / n};
    double worst = 0;
    for (int L = 0; L < 2; ++L) {
      const auto& g = layers[L];
      const double v = ff::layer_volume(g, g.x.data(), g.y.data(), g.z.data(), g.nf);
      worst = std::max(worst, std::abs(v / analytic_volume(t, radii[L]) - 1));
    }
    EXPECT_LT(worst, 4e-3) << "N = " << n;
    EXPECT_LT(worst, prev / 3) << "N = " << n << ": an inscribed mesh converges like h^2";
    prev = worst;
  }
}

TEST(Torus, FibersAreHalfAMeshWidthApartAndCloseOnThemselves) {
  const ff::torus_spec t = paper_torus();
  const int n = 64;
  const double h = 1.0 / n;
  for (const auto& g : ff::build_torus(t, n)) {
    EXPECT_EQ(g.np % t.m, 0);
    EXPECT_NEAR(g.ds, h / 2, 0.02 * h);
    EXPECT_NEAR(g.dq, h / 2, 0.02 * h);
    // Fiber nf wraps to fiber 0 shifted by wrap_shift: that neighbour is as near as fiber 1 is.
    auto dist = [&](int l0, int k0, int l1, int k1) {
      const size_t a = size_t(k0) * g.nf + l0, b = size_t(k1) * g.nf + l1;
      return std::hypot(g.x[a] - g.x[b], g.y[a] - g.y[b], g.z[a] - g.z[b]);
    };
    const int k = g.np / 5, kw = ((k + g.wrap_shift) % g.np + g.np) % g.np;
    EXPECT_NEAR(dist(g.nf - 1, k, 0, kw), dist(0, k, 1, k), 0.05 * dist(0, k, 1, k));
    EXPECT_LT(dist(g.nf - 1, k, 0, kw), h);
  }
}

TEST(Torus, BumpAmplitudeOfTheInitialTubeIsMinusEpsR) {
  const ff::torus_spec t = paper_torus();
  const auto g = ff::build_torus(t, 64)[0];
  const double a = ff::bump_amplitude(t, g, g.x.data(), g.y.data(), g.z.data(), g.nf);
  EXPECT_NEAR(a, -t.amplitude * t.minor_radius, 0.01 * t.amplitude * t.minor_radius);
}

// The floor: 100 steps at 32^3, status ok, every chamber within 1%, D.u at round-off.
TEST(Torus, HundredStepsAt32KeepVolumesWithinOnePercent) {
  namespace fs = std::filesystem;
  const fs::path out = fs::temp_directory_path() / "ff_test_torus32";
  fs::remove_all(out);
  ff::run_options o;
  o.scene = std::string(FF_SOURCE_DIR) + "/scenes/torus.toml";
  o.sets = {"grid=32"};
  o.steps = 100, o.out = out.string(), o.quiet = true;
  ASSERT_EQ(ff::run_command(o), ff::exit_ok);
  const auto d = nlohmann::json::parse(std::ifstream(out / "summary.json"));
  EXPECT_EQ(d["status"], "ok");
  for (const char* c : {"outer", "inner", "between"}) {
    EXPECT_LT(std::abs(d["volume_change"][c].get<double>()), 0.01) << c;
    EXPECT_NE(d["volume_change"][c].get<double>(), 0.0) << c << ": the volume was measured";
  }
  EXPECT_LT(d["max_divergence"].get<double>(), 1e-12);
  EXPECT_GT(d["kinetic_energy"].get<double>(), 0.0);
  // diagnostics.csv: the initial row and one row per step
  std::ifstream csv(out / "diagnostics.csv");
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 1 + 1 + 100);
}

}  // namespace
