// torus.relax_time: the relaxed start is nearer equilibrium than the approximate formula.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/cli_util.hpp"

namespace {

double energy_after_10_steps(const std::string& relax) {
  const fs::path d = scratch("relax_" + relax);
  const std::string torus = std::string(FF_SOURCE_DIR) + "/scenes/torus.toml";
  const result r =
      run(torus + " --set grid=32 --set torus.amplitude=0 --set torus.relax_time=" + relax +
              " --steps 10 --quiet --out " + (d / "o").string(),
          d);
  EXPECT_EQ(r.status, 0) << r.err;
  return nlohmann::json::parse(std::ifstream(d / "o" / "summary.json"))["kinetic_energy"];
}

// With no bump the start-up flow is the torus's adjustment to its equilibrium: relaxed for one
// period first, the flow 10 steps in is a small fraction of the unrelaxed one (measured 0.044).
TEST(Relax, RelaxedTorusStartsNearerRest) {
  const double plain = energy_after_10_steps("0"), relaxed = energy_after_10_steps("0.0625");
  EXPECT_GT(plain, 0.01);
  EXPECT_LT(relaxed, 0.1 * plain);
}

}  // namespace
