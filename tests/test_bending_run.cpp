// Open fibers with bending stiffness (fibers[].bending, kernels/bending.hpp) in runs: a bent
// sheet relaxes, its bending energy going to the fluid (kinetic energy plus the integrated
// dissipation), on both couplings; the scene's bad values are refused. (Not under the
// sanitizers: the kernels' own tests are, in test_bending.cpp.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "solver/api/simulation.hpp"
#include "tests/scene_text.hpp"

namespace {

using ff::simulation;
using ff::simulation_options;
using ff::test::arc_sheet;

// The distance between fiber 0's ends.
double span(simulation& s, int np) {
  const std::vector<double> p = s.points();
  const double* e = p.data() + 3 * (np - 1);
  return std::hypot(e[0] - p[0], e[2] - p[2]);
}

// Kinetic plus elastic (bending) energy falls by the integrated dissipation within 5% (a force
// not the energy's gradient, or spread with another weight, would miss it), and the arc opens.
// (kappa 0.001: 70% of the energy goes in 300 steps; at 0.01, 95%, most of it in the first
// steps, where the scheme's own first-order loss is 12%.)
void relaxes(const std::string& coupling) {
  const double kappa = 0.001;
  simulation s = simulation::from_text(arc_sheet(kappa), "arc.toml", {"coupling=" + coupling}, {});
  auto d = s.diagnostics();
  const double e0 = d.at("kinetic_energy") + d.at("elastic_energy"), span0 = span(s, 20);
  EXPECT_NEAR(d.at("elastic_energy"), kappa * 18 * 0.3 * std::sin(1.0 / 19) / (2 * 0.15 * 0.15),
              2e-3 * d.at("elastic_energy"));  // kappa L / (2 r^2), L the interior's length
  double t = 0, rate = d.at("dissipation"), dissipated = 0;
  for (int i = 0; i < 300; ++i) {
    d = s.step(1);
    dissipated += (d.at("t") - t) * (rate + d.at("dissipation")) / 2;
    t = d.at("t"), rate = d.at("dissipation");
  }
  const double lost = e0 - d.at("kinetic_energy") - d.at("elastic_energy");
  std::printf("%s: energy lost %.5g of %.5g, dissipated %.5g; span %.4f to %.4f\n",
              coupling.c_str(), lost, e0, dissipated, span0, span(s, 20));
  ASSERT_GT(lost, 0.5 * e0);
  EXPECT_NEAR(dissipated / lost, 1.0, 0.05);
  EXPECT_GT(span(s, 20), span0 + 0.01);
}

TEST(BendingRun, ABentSheetRelaxesItsEnergyToTheFluid) { relaxes("paper"); }
TEST(BendingRun, ABentSheetRelaxesOnTheImplicitCouplingToo) { relaxes("implicit"); }

// The reference kernels (scalar Newton, scalar bending) and the SIMD ones give the same sheet
// after 50 steps of the implicit coupling, to round-off.
TEST(BendingRun, RefAndSimdKernelsAgree) {
  simulation_options ref, simd;
  ref.kernels = "ref";
  simulation a = simulation::from_text(arc_sheet(0.001, 12), "a.toml", {"coupling=implicit"}, ref);
  simulation b = simulation::from_text(arc_sheet(0.001, 12), "a.toml", {"coupling=implicit"}, simd);
  a.step(50), b.step(50);
  const std::vector<double> pa = a.points(), pb = b.points();
  ASSERT_EQ(pa.size(), pb.size());
  double moved = 0;
  for (std::size_t i = 0; i < pa.size(); ++i) EXPECT_NEAR(pa[i], pb[i], 1e-12) << i;
  const std::vector<double> p0 =
      simulation::from_text(arc_sheet(0.001, 12), "a.toml", {}, {}).points();
  for (std::size_t i = 0; i < pa.size(); ++i) moved = std::max(moved, std::abs(pa[i] - p0[i]));
  EXPECT_GT(moved, 1e-3);  // the sheet moved: the agreement is not of two resting states
}

TEST(BendingRun, BadValuesAreRefused) {
  for (const auto& [set, needle] :
       {std::pair<std::string, std::string>{"fibers.0.bending=-1",
                                            "fibers[0].bending must be >= 0"},
        {"fibers[0].bending=-1", "fibers[0].bending must be >= 0"},  // as the message names it
        {"fibers.0.closed=true", "fibers[0].bending acts on open fibers only"}}) {
    try {
      simulation::from_text(arc_sheet(0.01, 2), "arc.toml", {set}, {});
      ADD_FAILURE() << set << " was taken";
    } catch (const ff::input_error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  }
}

}  // namespace
