// The command line of the streamed schedule and the plane store: --schedule gives the state of
// the phases schedule (the torus, a fibers scene; float; the smallest central memory), bad sizes
// and stores are refused on one line, a store that cannot be written ends with status 4 and
// leaves the earlier checkpoints as they were, bench-step times both schedules in turns.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "tests/cli_util.hpp"

namespace {

const std::string torus = std::string(FF_SOURCE_DIR) + "/scenes/torus.toml";
const std::string rings = std::string(FF_SOURCE_DIR) + "/scenes/rings.toml";

std::string bytes(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The checksum of `args` run into d/name (status 0 expected).
std::string checksum(const fs::path& d, const std::string& name, const std::string& args) {
  const result r = run(args + " --quiet --out " + (d / name).string(), d);
  EXPECT_EQ(r.status, 0) << args << "\n" << r.err;
  return summary(d / name).value("state_checksum", "?");
}

TEST(CliStreamed, SchedulesGiveTheSameChecksum) {
  const fs::path d = scratch("schedules");
  for (const std::string& base :
       {torus + " --set grid=32 --steps 20", torus + " --set grid=48 --steps 10 --precision float",
        rings + " --steps 20"}) {
    const std::string c = checksum(d, "p", base + " --threads 1");
    EXPECT_EQ(checksum(d, "s1", base + " --schedule streamed --threads 1"), c) << base;
    EXPECT_EQ(checksum(d, "s2", base + " --schedule streamed --threads 2"), c) << base;
    const auto j = summary(d / "s2");
    EXPECT_EQ(j["schedule"], "streamed");
    EXPECT_GT(j["central_memory_bytes"].get<double>(), 0);
  }
}

// The smallest central memory that works, as the refusal of 1K names it: the file store's
// state is the memory's, its I/O counted, its files gone at the end.
TEST(CliStreamed, TheSmallestCentralMemoryGivesTheSameChecksum) {
  const fs::path d = scratch("smallest");
  const std::string base = torus + " --set grid=48 --steps 8 --threads 2";
  const result r = run(base + " --central-memory 1K --out " + (d / "tiny").string(), d);
  ASSERT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  const auto at = r.err.find("smallest that works is ");
  ASSERT_NE(at, std::string::npos) << r.err;
  const std::string size = r.err.substr(at + 23, r.err.find(' ', at + 23) - at - 23);
  const std::string c = checksum(d, "mem", base);
  EXPECT_EQ(
      checksum(d, "ooc", base + " --central-memory " + size + " --store " + (d / "st").string()),
      c);
  const auto j = summary(d / "ooc");
  EXPECT_EQ(j["store_ring_planes"], 8);
  EXPECT_GT(j["store_bytes_read"].get<double>(), 0);
  EXPECT_GT(j["store_bytes_written"].get<double>(), 0);
  EXPECT_LE(j["central_memory_bytes"].get<double>(), std::stod(size) * (1 << 20));
  EXPECT_TRUE(fs::is_empty(d / "st"));
}

TEST(CliStreamed, BadSchedulesAndSizesAreOneLine) {
  const fs::path d = scratch("bad");
  for (const std::string& args :
       {torus + " --schedule sideways", torus + " --central-memory lots",
        torus + " --set grid=36 --central-memory 1G", torus + " --store /tmp/x",
        torus + " --schedule phases --central-memory 1G"}) {
    const result r = run(args + " --steps 1 --out " + (d / "out").string(), d);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
  }
}

// A store that cannot be made: status 4, one line naming it; the checkpoints of the run before
// it, restarted from, are the bytes they were.
TEST(CliStreamed, AStoreThatCannotBeWrittenExitsFourAndKeepsTheCheckpoints) {
  const fs::path d = scratch("unwritable");
  const fs::path out = d / "out";
  ASSERT_EQ(
      run(torus + " --set grid=16 --steps 4 --checkpoint-every 2 --quiet --out " + out.string(), d)
          .status,
      0);
  std::vector<std::pair<fs::path, std::string>> before;
  for (const auto& e : fs::directory_iterator(out))
    if (e.path().extension() == ".ck") before.push_back({e.path(), bytes(e.path())});
  ASSERT_EQ(before.size(), 2u);
  std::ofstream(d / "a_file") << "not a directory";
  const result r = run("--restart " + (out / "checkpoint_4.ck").string() +
                           " --steps 2 --central-memory 4M --store " +
                           (d / "a_file" / "store").string() + " --quiet --out " + out.string(),
                       d);
  EXPECT_EQ(r.status, 4) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("a_file"), std::string::npos) << r.err;
  for (const auto& [f, b] : before) EXPECT_EQ(bytes(f), b) << f;
}

// A disk that fills (here a file size limit of 64 KiB, SIGXFSZ ignored as a full disk would not
// send it): status 4 and one line saying what could not be written.
TEST(CliStreamed, AFullDiskExitsFour) {
  const fs::path d = scratch("full");
  const std::string cmd = "sh -c \"trap '' XFSZ; ulimit -f 64; exec " + std::string(FF_BINARY) +
                          " run " + torus +
                          " --set grid=32 --steps 2 --central-memory 8M --quiet --out " +
                          (d / "out").string() + "\" 2>" + (d / "stderr").string();
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 4);
  const std::string err = bytes(d / "stderr");
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find("plane store file"), std::string::npos) << err;
}

// A run that blows up in the streamed schedule keeps its last good state (the READ copy) as the
// phases schedule does: the same checkpoint, byte for byte.
TEST(CliStreamed, BlowUpKeepsTheSameLastGoodState) {
  const fs::path d = scratch("blowup_streamed");
  const std::string args =
      torus +
      " --set grid=32 --set torus.rest_length=0.95 --set torus.stiffness=7200 --steps 60 --quiet";
  std::string ck[2];
  for (int s = 0; s < 2; ++s) {
    const fs::path out = d / (s ? "s" : "p");
    const result r = run(args + (s ? " --schedule streamed" : "") + " --out " + out.string(), d);
    EXPECT_EQ(r.status, 3) << r.err;
    const auto j = summary(out);
    ck[s] = bytes(j["checkpoints"].back().get<std::string>());
  }
  EXPECT_FALSE(ck[0].empty());
  EXPECT_EQ(ck[0], ck[1]);
}

TEST(CliStreamed, BenchStepTimesBothSchedules) {
  const fs::path d = scratch("bench_schedules");  // not Cli's "bench": ctest runs them at once
  const result r =
      run("--grid 16 --threads 2 --schedule phases,streamed --steps 2 --warmup 1 --out " +
              (d / "b.json").string(),
          d, "bench-step");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(std::ifstream(d / "b.json"));
  ASSERT_EQ(j["results"].size(), 2u);
  EXPECT_EQ(j["results"][0]["schedule"], "phases");
  EXPECT_EQ(j["results"][1]["schedule"], "streamed");
  EXPECT_EQ(j["results"][1]["phases"].size(), 5u);
  for (const auto& e : j["results"])
    for (const auto& [name, sec] : e["phases"].items()) EXPECT_GT(sec.get<double>(), 0) << name;
  EXPECT_EQ(run("--grid 16 --schedule diagonal", d, "bench-step").status, 2);
}

}  // namespace
