// The divergence-free interaction in the solver (scenes/torus_tight.toml): the same state for 1
// and 2 threads, bit-exact restart (the checkpoint records it), summary.json's `interaction`,
// the lattice velocity still discretely divergence-free, the torus keeping its volumes where the
// paper's method leaks (measured against the volumes the run starts from), and the refusals.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"

namespace {

const std::string tight = std::string(FF_SOURCE_DIR) + "/scenes/torus_tight.toml";
const std::string torus = std::string(FF_SOURCE_DIR) + "/scenes/torus.toml";

TEST(DivfreeRun, ThreadsRestartAndSummary) {
  const fs::path d = scratch("divfree_run");
  const std::string common = tight + " --set grid=32 --set dt=0.0005 --quiet";
  std::string sum[2];
  for (int t = 1; t <= 2; ++t) {
    const fs::path o = d / ("t" + std::to_string(t));
    const result r =
        run(common + " --steps 12 --threads " + std::to_string(t) + " --out " + o.string(), d);
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = summary(o);
    EXPECT_EQ(j["interaction"], "divfree");
    EXPECT_EQ(j["kernel"], "bspline3");
    EXPECT_LT(j["max_divergence"].get<double>(), 1e-9);  // D.u = 0 after the projection
    sum[t - 1] = j["state_checksum"];
  }
  EXPECT_EQ(sum[0], sum[1]);
  const fs::path h = d / "half";
  ASSERT_EQ(run(common + " --steps 6 --checkpoint-every 6 --out " + h.string(), d).status, 0);
  std::ifstream ck(h / "checkpoint_6.ck", std::ios::binary);
  const std::string head((std::istreambuf_iterator<char>(ck)), {});
  EXPECT_NE(head.find("\"interaction\":\"divfree\""), std::string::npos);
  const fs::path re = d / "re";
  const result r = run("--restart " + (h / "checkpoint_6.ck").string() +
                           " --steps 6 --threads 2 --quiet --out " + re.string(),
                       d);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(summary(re)["state_checksum"], sum[0]);
  EXPECT_EQ(summary(re)["interaction"], "divfree");
}

TEST(DivfreeRun, PaperInteractionIsTheDefaultAndSaysSo) {
  const fs::path d = scratch("divfree_default");
  ASSERT_EQ(run(torus + " --set grid=16 --steps 1 --quiet --out " + (d / "o").string(), d).status,
            0);
  EXPECT_EQ(summary(d / "o")["interaction"], "paper");
}

// The leak: the torus at rest under its pressure jump (no bump), 32^3 at half the paper's dt,
// 60 steps. The paper's method loses volume steadily; the divergence-free pair 10x less.
TEST(DivfreeRun, TubeAtRestLeaksTenTimesLess) {
  const fs::path d = scratch("divfree_leak");
  double loss[2];
  int i = 0;
  for (const char* in : {"paper", "divfree"}) {
    const fs::path o = d / in;
    const result r = run(torus + " --set grid=32 --set dt=0.0005 --set torus.amplitude=0 " +
                             "--set interaction=" + in + " --steps 60 --quiet --out " + o.string(),
                         d);
    ASSERT_EQ(r.status, 0) << r.err;
    const auto v = summary(o)["volume_change"];
    loss[i++] = std::abs(v["outer"].get<double>()) + std::abs(v["inner"].get<double>());
  }
  EXPECT_GT(loss[0], 1e-3);  // the paper's: a measurable leak
  EXPECT_LT(loss[1], 0.1 * loss[0]) << loss[0] << " " << loss[1];
}

TEST(DivfreeRun, RefusalsAreOneLine) {
  const fs::path d = scratch("divfree_refused");
  const struct {
    std::string args, says;
  } cases[] = {
      {tight + " --set interaction=curl", "unknown interaction 'curl' (paper, divfree)"},
      {tight + " --schedule streamed", "phases schedule only"},
  };
  for (const auto& c : cases) {
    const result r = run(c.args + " --set grid=16 --steps 1 --out " + (d / "o").string(), d);
    EXPECT_EQ(r.status, 2) << c.args;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
}

}  // namespace
