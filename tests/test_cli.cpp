// The fiberflow command: bad input exits 2 with one line, a blow-up exits 3 and says so.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/cli_util.hpp"

namespace {
namespace fs = std::filesystem;

const char* fibers_scene =
    "scene = \"fibers\"\ngrid = 16\nsteps = 2\n[[fibers]]\nfile = \"ring.csv\"\n"
    "law = \"linear\"\nstiffness = 1.0\nspacing = 0.03\n";

std::string ring_csv(int np) {
  std::ostringstream os;
  os << "fiber,x,y,z\n";
  for (int k = 0; k < np; ++k)
    os << "0," << 0.5 + 0.2 * std::cos(2 * M_PI * k / np) << ","
       << 0.5 + 0.2 * std::sin(2 * M_PI * k / np) << ",0.5\n";
  return os.str();
}

// One line on stderr naming the problem, status 2, and DIR/error.txt holding that line.
void expect_bad(const fs::path& dir, const std::string& args, const std::string& needle) {
  const result r = run(args + " --out " + (dir / "out").string(), dir);
  EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << "expected '" << needle << "' in: " << r.err;
  EXPECT_FALSE(fs::exists(dir / "out" / "summary.json"));
}

TEST(Cli, UnknownKeyIsRefusedWithASuggestion) {
  const fs::path d = scratch("unknown");
  write(d / "s.toml", "scene = \"torus\"\ngrid = 32\nsteps = 2\n[fluid]\nmhu = 0.1\n");
  expect_bad(d, (d / "s.toml").string(), "unknown key 'fluid.mhu' (did you mean 'fluid.mu'?)");
  write(d / "t.toml", "grid = 32\nsteps = 2\nbogus_key = 1\nscene = \"torus\"\n");
  expect_bad(d, (d / "t.toml").string(), "bogus_key");
}

TEST(Cli, BadGridsAndValues) {
  const fs::path d = scratch("grid");
  write(d / "s.toml", "scene = \"torus\"\ngrid = 32\nsteps = 2\n");
  const std::string s = (d / "s.toml").string();
  expect_bad(d, s + " --set grid=33", "grid must be even");
  expect_bad(d, s + " --set grid=6", ">= 8");
  expect_bad(d, s + " --set fluid.rho=-1", "fluid.rho");
  expect_bad(d, s + " --set dt=0", "dt must be > 0");
  expect_bad(d, s + " --set kernel=gauss", "unknown kernel");
  expect_bad(d, s + " --set grid=\\\"big\\\"", "must be an integer");
  expect_bad(d, s + " --set torus.law=hooke", "unknown law");
  expect_bad(d, s + " --precision half", "--precision");
}

TEST(Cli, MissingFilesAreNamed) {
  const fs::path d = scratch("missing");
  expect_bad(d, (d / "nope.toml").string(), "not found");
  write(d / "s.toml", fibers_scene);
  expect_bad(d, (d / "s.toml").string(), "ring.csv' not found");
}

TEST(Cli, MalformedCsvNamesItsLine) {
  const fs::path d = scratch("csv");
  write(d / "s.toml", fibers_scene);
  const std::string s = (d / "s.toml").string();
  const std::string good = ring_csv(24);
  write(d / "ring.csv", "fiber,x,y\n0,0.5,0.5\n");
  expect_bad(d, s, "ring.csv:1: header");
  write(d / "ring.csv", good + "0,0.5,abc,0.5\n");
  expect_bad(d, s, "ring.csv:26: column y is not a number");
  write(d / "ring.csv", good + "0,0.5,nan,0.5\n");
  expect_bad(d, s, "ring.csv:26: column y is not finite");
  write(d / "ring.csv", good + "0,0.5,1500,0.5\n");
  expect_bad(d, s, "ring.csv:26: point beyond |x|, |y|, |z| <= 1000");
  write(d / "ring.csv", "fiber,x,y,z\n0,0.5,0.5,0.5\n0,0.6,0.5,0.5\n");
  expect_bad(d, s, "needs >= 3");
  write(d / "ring.csv", good + "1,0.5,0.5\n");
  expect_bad(d, s, "ring.csv:26: expected 4 columns");
}

TEST(Cli, AGoodFibersSceneRuns) {
  const fs::path d = scratch("good");
  write(d / "s.toml", fibers_scene);
  write(d / "ring.csv", ring_csv(60));
  const result r = run((d / "s.toml").string() + " --quiet --out " + (d / "out").string(), d);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(std::ifstream(d / "out" / "summary.json"));
  EXPECT_EQ(j["fibers"], 1);
  EXPECT_EQ(j["fiber_points"], 60);
  EXPECT_EQ(j["status"], "ok");
}

// Past the explicit limit at 32^3 (sigma'(1) = 720 with beta = dt; see docs/calibration.md) the
// torus's kinetic energy grows step after step until the CFL number passes 1: status 3,
// "unstable", the step that failed, and the rows up to it kept.
TEST(Cli, BlowUpExitsThreeAndKeepsTheDiagnostics) {
  const fs::path d = scratch("blowup");
  const std::string scene = std::string(FF_SOURCE_DIR) + "/scenes/torus.toml";
  const result r =
      run(scene + " --set grid=32 --set torus.rest_length=0.95 --set torus.stiffness=7200" +
              " --steps 60 --quiet --out " + (d / "out").string(),
          d);
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("unstable"), std::string::npos) << r.err;
  const auto j = nlohmann::json::parse(std::ifstream(d / "out" / "summary.json"));
  EXPECT_EQ(j["status"], "unstable");
  const int failed = j["failed_step"], done = j["steps_completed"];
  EXPECT_EQ(done, failed - 1);
  EXPECT_GT(failed, 3);  // it grew: not a start that is already too fast
  std::ifstream csv(d / "out" / "diagnostics.csv");
  std::vector<double> ke;
  std::string line;
  std::getline(csv, line);
  while (std::getline(csv, line))
    ke.push_back(std::stod(line.substr(line.find(',', line.find(',') + 1) + 1)));
  ASSERT_EQ(int(ke.size()), failed + 1);  // steps 0 .. failed
  EXPECT_GT(ke.back(), 10 * ke[2]);       // the energy ran away
}

// A Newton iteration that cannot meet its tolerance is an unstable step too.
TEST(Cli, NewtonFailureExitsThree) {
  const fs::path d = scratch("newton");
  const std::string scene = std::string(FF_SOURCE_DIR) + "/scenes/torus.toml";
  const result r =
      run(scene + " --set grid=16 --set beta=1 --set newton.max_iter=1 --steps 5 --quiet --out " +
              (d / "out").string(),
          d);
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("Newton"), std::string::npos) << r.err;
}

// Command-line mistakes are bad input too: one line, status 2.
TEST(Cli, BadOptionsAreOneLine) {
  const fs::path d = scratch("options");
  const std::string scene = std::string(FF_SOURCE_DIR) + "/scenes/torus.toml";
  for (const std::string& args :
       {scene + " --bogus", scene + " --threads x", scene + " --steps 0", scene + " --steps -3",
        scene + " --kernels avx", std::string("")}) {
    const result r = run(args, d);
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
  }
  expect_bad(d, scene + " --set grid=4294967312", "grid");
  expect_bad(d, scene + " --set torus.m=0", "torus.m");
}

// --threads reaches the solver, and the state does not depend on it.
TEST(Cli, OneAndTwoThreadsGiveTheSameChecksum) {
  const fs::path d = scratch("threads");
  const std::string scene = std::string(FF_SOURCE_DIR) + "/scenes/torus.toml";
  std::string sum[2];
  for (int t = 1; t <= 2; ++t) {
    const fs::path o = d / ("t" + std::to_string(t));
    const result r = run(scene + " --set grid=32 --steps 6 --quiet --threads " + std::to_string(t) +
                             " --out " + o.string(),
                         d);
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = nlohmann::json::parse(std::ifstream(o / "summary.json"));
    EXPECT_EQ(j["threads"], t);
    sum[t - 1] = j["state_checksum"];
  }
  EXPECT_EQ(sum[0], sum[1]);
}

TEST(Cli, BenchStepWritesEveryEntry) {
  const fs::path d = scratch("bench");
  const result r =
      run("--grid 16 --threads 1,2 --steps 2 --warmup 1 --out " + (d / "b.json").string(), d,
          "bench-step");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(std::ifstream(d / "b.json"));
  ASSERT_EQ(j["results"].size(), 2u);
  for (const auto& e : j["results"]) {
    EXPECT_EQ(e["grid"], 16);
    EXPECT_EQ(e["precision"], "double");
    EXPECT_EQ(e["phases"].size(), 10u);  // the phases schedule's
    for (const auto& [name, sec] : e["phases"].items()) EXPECT_GT(sec.get<double>(), 0) << name;
    EXPECT_EQ(e["steps"], 2);
    const double s = e["seconds_per_step"], f = e["fft3d_seconds"];
    EXPECT_GT(s, 0);
    EXPECT_GT(f, 0);
    EXPECT_NEAR(e["step_over_fft3d"].get<double>(), s / f, 1e-9 * s / f);
  }
  EXPECT_EQ(j["results"][1]["threads"], 2);
}

TEST(Cli, BenchStepBadOptionsAreOneLine) {
  const fs::path d = scratch("bench_bad");
  for (const char* args : {"--grid 7", "--grid 16,x", "--threads 0", "--precision half",
                           "--scene nosuch", "--steps -1"}) {
    const result r = run(args, d, "bench-step");
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
  }
}

// The fast version of the convergence study: three grids, one step of the coarsest; every key
// written, and each ratio row the quotient of the two pair rows above it.
TEST(Cli, ConvergeWritesBothTables) {
  const fs::path d = scratch("converge");
  const std::string scene = std::string(FF_SOURCE_DIR) + "/scenes/torus.toml";
  const std::string dt24 = "0.0017361111111111111";  // 2^-12 (64/24)^2: 1, 4 and 16 steps
  const result r =
      run(scene + " --grids 24,48,96 --time " + dt24 + " --out " + d.string(), d, "converge");
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_TRUE(fs::exists(d / "convergence.md"));
  for (int n : {24, 48, 96})
    EXPECT_GT(fs::file_size(d / ("planes_" + std::to_string(n) + ".npy")),
              size_t(3 * 4 * n * n * 8));
  const auto j = nlohmann::json::parse(std::ifstream(d / "convergence.json"));
  EXPECT_EQ(j["grids"], nlohmann::json({24, 48, 96}));
  EXPECT_TRUE(j.contains("time") && j.contains("shell"));
  EXPECT_EQ(j["steps"]["96"], 16);
  for (const char* t : {"table1", "table2"}) {
    const auto& rows = j[t];
    ASSERT_EQ(rows.size(), 3u) << t;
    EXPECT_EQ(rows[0]["pair"], nlohmann::json({24, 48}));
    EXPECT_EQ(rows[1]["pair"], nlohmann::json({48, 96}));
    EXPECT_TRUE(rows[2]["ratio"].get<bool>());
    for (const char* k : {"L1", "L2", "Max"}) {
      const double a = rows[0][k], b = rows[1][k];
      EXPECT_GT(a, 0) << t << " " << k;
      EXPECT_NEAR(rows[2][k].get<double>(), b / a, 1e-12 * b / a) << t << " " << k;
    }
  }
}

TEST(Cli, ConvergeBadOptionsAreOneLine) {
  const fs::path d = scratch("converge_bad");
  const std::string scene = std::string(FF_SOURCE_DIR) + "/scenes/torus.toml";
  for (const std::string& args :
       {scene + " --grids 32,48", scene + " --grids 32", scene + " --time 0.001",
        scene + " --time -1", std::string("nosuch.toml")}) {
    const result r = run(args + " --out " + (d / "o").string(), d, "converge");
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
  }
}

}  // namespace
