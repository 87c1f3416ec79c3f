// Checkpoint and restart: bit-identical continuation for 1 and 2 threads, float and double;
// refusals of broken checkpoints; the last two kept; a blow-up leaves the last good state.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/cli_util.hpp"

namespace {

const std::string torus = std::string(FF_SOURCE_DIR) + "/scenes/torus.toml";

std::vector<fs::path> checkpoints(const fs::path& d) {
  std::vector<fs::path> v;
  for (const auto& e : fs::directory_iterator(d))
    if (e.path().extension() == ".ck") v.push_back(e.path());
  const auto step = [](const fs::path& p) { return std::atol(p.stem().c_str() + 11); };
  std::sort(v.begin(), v.end(),
            [&](const fs::path& a, const fs::path& b) { return step(a) < step(b); });
  return v;
}

class Restart : public ::testing::TestWithParam<std::tuple<const char*, int>> {};
INSTANTIATE_TEST_SUITE_P(PrecisionThreads, Restart,
                         ::testing::Combine(::testing::Values("double", "float"),
                                            ::testing::Values(1, 2)));

// 16 steps straight against 8 steps, a checkpoint, and 8 more from it (on the other thread
// count, too): the same state_checksum, bit for bit.
TEST_P(Restart, ContinuesBitForBit) {
  const auto [prec, threads] = GetParam();
  const fs::path d = scratch(std::string("restart_") + prec + std::to_string(threads));
  const std::string common = " --set grid=32 --quiet --precision " + std::string(prec);
  const std::string th = " --threads " + std::to_string(threads);
  ASSERT_EQ(run(torus + common + th + " --steps 16 --out " + (d / "full").string(), d).status, 0);
  ASSERT_EQ(
      run(torus + common + th + " --steps 8 --checkpoint-every 4 --out " + (d / "half").string(), d)
          .status,
      0);
  const auto ck = checkpoints(d / "half");
  ASSERT_EQ(ck.size(), 2u);  // steps 4 and 8, the last two
  EXPECT_EQ(ck.back().filename(), "checkpoint_8.ck");
  const std::string other = " --threads " + std::to_string(3 - threads);
  for (const std::string& t : {th, other}) {
    const fs::path o = d / ("rest" + t.substr(t.size() - 1));
    const result r = run(
        "--restart " + ck.back().string() + " --steps 8 --quiet" + t + " --out " + o.string(), d);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(summary(o)["state_checksum"], summary(d / "full")["state_checksum"]) << t;
    EXPECT_EQ(summary(o)["steps_completed"], 16);
    EXPECT_EQ(summary(o)["precision"], prec);
  }
}

// One line, status 2, for each way a checkpoint can be wrong.
TEST(Checkpoint, BrokenOrForeignCheckpointsAreRefused) {
  const fs::path d = scratch("ck_refused");
  fs::copy_file(torus, d / "torus.toml");
  ASSERT_EQ(run((d / "torus.toml").string() +
                    " --set grid=16 --steps 2 --checkpoint-every 2 "
                    "--quiet --out " +
                    (d / "a").string(),
                d)
                .status,
            0);
  const fs::path ck = checkpoints(d / "a").back();
  std::string bytes;
  {
    std::ifstream in(ck, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  auto variant = [&](const std::string& name, std::string b) {
    std::ofstream(d / name, std::ios::binary) << b;
    return (d / name).string();
  };
  std::string flipped = bytes, version = bytes;
  flipped[bytes.size() / 2] ^= 0x10;
  version[8] = 9;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--restart " + variant("trunc.ck", bytes.substr(0, bytes.size() / 2)), "truncated"},
      {"--restart " + variant("tiny.ck", bytes.substr(0, 100)), "truncated"},
      {"--restart " + variant("flip.ck", flipped), "checksum"},
      {"--restart " + variant("version.ck", version), "format version 9"},
      {"--restart " + variant("text.ck", "grid = 32\n"), "not a fiberflow checkpoint"},
      {"--restart " + (d / "missing.ck").string(), "not found"},
      {"--restart " + ck.string() + " --set grid=32", "no --set"},
      {torus + " --restart " + ck.string(), "is of scene"},
  };
  for (const auto& [args, says] : cases) {
    const result r = run(args + " --steps 1 --quiet --out " + (d / "o").string(), d);
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(says), std::string::npos) << "'" << says << "' not in " << r.err;
  }
  // The checkpoint holds its scene's text: an edit of the file since, or its removal, changes
  // nothing of a restart (format 2; a format-1 checkpoint needs the file unchanged).
  const result before =
      run("--restart " + ck.string() + " --steps 1 --quiet --out " + (d / "o1").string(), d);
  ASSERT_EQ(before.status, 0) << before.err;
  std::ofstream(d / "torus.toml", std::ios::app) << "grid = 32\n";  // (a key twice: not TOML)
  fs::rename(d / "torus.toml", d / "moved.toml");
  const result r =
      run("--restart " + ck.string() + " --steps 1 --quiet --out " + (d / "o2").string(), d);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(summary(d / "o2")["state_checksum"], summary(d / "o1")["state_checksum"]);
}

// A blow-up writes the state before the failing step; restarting from it fails at that step.
TEST(Checkpoint, BlowUpLeavesTheLastGoodState) {
  const fs::path d = scratch("ck_blowup");
  const std::string stiff = torus +
                            " --set grid=16 --set beta=0 "
                            "--steps 50 --quiet";
  const result r = run(stiff + " --out " + (d / "a").string(), d);
  ASSERT_EQ(r.status, 3) << r.err;
  const auto s = summary(d / "a");
  const int failed = s["failed_step"];
  ASSERT_GT(failed, 1);
  char name[40];
  std::snprintf(name, sizeof name, "checkpoint_%d.ck", failed - 1);
  EXPECT_TRUE(fs::exists(d / "a" / name));
  EXPECT_NE(s["message"].get<std::string>().find(name), std::string::npos) << s["message"];
  const result again =
      run("--restart " + (d / "a" / name).string() + " --quiet --out " + (d / "b").string(), d);
  EXPECT_EQ(again.status, 3) << again.err;
  EXPECT_EQ(summary(d / "b")["failed_step"], failed);
}

}  // namespace
