// What a new user meets first: the bare command, --version, a mistyped option, options a restart
// would ignore, keys that act only with another key, and where a timing run blows up.
#include <gtest/gtest.h>

#include <cctype>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "tests/cli_util.hpp"

namespace {

const std::string torus = std::string(FF_SOURCE_DIR) + "/scenes/torus.toml";

std::string text_of(const fs::path& f) {
  std::stringstream ss;
  ss << std::ifstream(f).rdbuf();
  return ss.str();
}

// The version CMakeLists.txt gives the project: project(fiberflow VERSION x.y.z ...).
std::string project_version() {
  const std::string s = text_of(fs::path(FF_SOURCE_DIR) / "CMakeLists.txt");
  const std::string key = "project(fiberflow VERSION ";
  const std::size_t at = s.find(key);
  if (at == std::string::npos) return "";
  const std::size_t from = at + key.size();
  return s.substr(from, s.find_first_not_of("0123456789.", from) - from);
}

// The --options of a line: each "--" followed by lower-case letters and dashes.
std::vector<std::string> options_of(const std::string& line) {
  std::vector<std::string> out;
  std::size_t at = line.find("--");
  while (at != std::string::npos) {
    std::size_t e = at + 2;
    while (e < line.size() && (std::islower(static_cast<unsigned char>(line[e])) || line[e] == '-'))
      ++e;
    if (e > at + 2) out.push_back(line.substr(at, e - at));
    at = line.find("--", e);
  }
  return out;
}

TEST(CliMessages, BareCommandPrintsTheHelpAndVersionTheVersion) {
  const fs::path d = scratch("bare");
  result r = run("", d, "");
  EXPECT_EQ(r.status, 0) << r.err;
  const std::string help = text_of(d / "stdout");
  for (const char* sub : {"run", "bench-step", "converge", "tradeoff", "stability"})
    EXPECT_NE(help.find(sub), std::string::npos) << help;
  ASSERT_FALSE(project_version().empty());
  r = run("", d, "--version");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(text_of(d / "stdout"), "fiberflow " + project_version() + "\n");
  r = run(torus + " --set grid=8 --steps 1 --quiet --out " + (d / "o").string(), d);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(summary(d / "o")["version"], project_version());
}

TEST(CliMessages, AMistypedOptionNamesItselfAndTheNearest) {
  const fs::path d = scratch("mistyped");
  result r = run(torus + " --stpes 10", d);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err,
            "fiberflow: error: unknown option '--stpes' (did you mean --steps?) (see fiberflow "
            "run --help)\n");
  r = run(torus + " --set grid=16 --zzqqxx", d);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unknown option '--zzqqxx'"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("did you mean"), std::string::npos) << r.err;  // nothing near
  r = run("--gird 16", d, "bench-step");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("(did you mean --grid?) (see fiberflow bench-step --help)"),
            std::string::npos)
      << r.err;
}

TEST(CliMessages, ARestartRefusesWhatItWouldIgnore) {
  const fs::path d = scratch("restart_opts"), o = d / "o";
  ASSERT_EQ(
      run(torus + " --set grid=8 --steps 2 --checkpoint-every 2 --quiet --out " + o.string(), d)
          .status,
      0);
  const std::string ck = (o / "checkpoint_2.ck").string();
  ASSERT_TRUE(fs::exists(ck));
  for (const auto& [opt, needle] :
       std::vector<std::pair<std::string, std::string>>{{"--precision float", "--precision"},
                                                        {"--kernels ref", "--kernels"},
                                                        {"--tolerance 0.1", "--tolerance"}}) {
    const result r =
        run("--restart " + ck + " " + opt + " --steps 1 --out " + (d / "r").string(), d);
    EXPECT_EQ(r.status, 2) << opt;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_EQ(text_of(d / "stdout"), "") << opt;  // refused before anything is chosen or run
  }
  EXPECT_EQ(
      run("--restart " + ck + " --precision double --quiet --out " + (d / "r").string(), d).status,
      2);  // given at all, even the checkpoint's own
}

TEST(CliMessages, ImplicitKeysNeedTheImplicitCoupling) {
  const fs::path d = scratch("implicit_keys");
  result r = run(torus + " --set implicit.tol=0.1 --out " + (d / "o").string(), d);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("[implicit] keys act only with coupling = \"implicit\""), std::string::npos)
      << r.err;
  EXPECT_TRUE(fs::exists(d / "o" / "error.txt"));
  // A scene of the implicit coupling switched to the paper's keeps its [implicit] table.
  r = run(std::string(FF_SOURCE_DIR) +
              "/scenes/torus_implicit.toml --set coupling=paper --set grid=8 --steps 1 --quiet "
              "--out " +
              (d / "p").string(),
          d);
  EXPECT_EQ(r.status, 0) << r.err;
}

// --set fibers.0.key on a scene whose fibers are not tables (a fuzzer's find): one line, status 2.
TEST(CliMessages, ASetIntoFibersThatAreNotTablesIsRefused) {
  const fs::path d = scratch("set_not_tables");
  std::ofstream(d / "s.toml") << "scene = \"fibers\"\nfibers = [1, 2]\n";
  const result r =
      run((d / "s.toml").string() + " --set fibers.0.stiffness=2 --out " + (d / "o").string(), d);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("fibers[0] is not a table"), std::string::npos) << r.err;
}

TEST(CliMessages, CentralMemoryNeedsAUnit) {
  const fs::path d = scratch("central_unit");
  const result r = run(torus + " --central-memory 64 --out " + (d / "o").string(), d);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("needs a unit"), std::string::npos) << r.err;
}

// A scene that blows up in bench-step's timing says where and why, as run does, and prints no
// table header for a table that never comes.
TEST(CliMessages, BenchStepSaysWhereTheSceneBlowsUp) {
  const fs::path d = scratch("bench_blowup");
  write(d / "stiff.toml",
        "scene = \"torus\"\ngrid = 32\nsteps = 60\n[torus]\nrest_length = 0.95\n"
        "stiffness = 7200\n");
  const result r =
      run("--scene " + (d / "stiff.toml").string() + " --grid 32 --threads 1 --warmup 3 --steps 60",
          d, "bench-step");
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("blows up at grid 32"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" at step "), std::string::npos) << r.err;
  EXPECT_EQ(text_of(d / "stdout"), "");
}

TEST(CliMessages, ConvergeKeepsTheReasonOfABadRun) {
  const fs::path d = scratch("converge_reason");
  result r = run(torus + " --grids 7,14 --out " + (d / "a").string(), d, "converge");
  EXPECT_EQ(r.status, 2);
  EXPECT_FALSE(fs::exists(d / "a"));  // refused before anything is made
  r = run(torus + " --set torus.m=0 --grids 16,32 --out " + (d / "b").string(), d, "converge");
  EXPECT_EQ(r.status, 2);
  ASSERT_TRUE(fs::exists(d / "b" / "error.txt"));
  EXPECT_NE(text_of(d / "b" / "error.txt").find("torus.m"), std::string::npos);
  r = run(torus + " --grids 16,32 --time 0.0078125 --out " + (d / "b").string(), d, "converge");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(d / "b" / "convergence.json"));
  EXPECT_FALSE(fs::exists(d / "b" / "error.txt"));  // the reason of the earlier run, gone
}

}  // namespace

// The README's command synopses name only what the program has: every --option of a
// `build/fiberflow COMMAND ...` line in its sh blocks is in that command's --help, and every
// tools/ command it shows exists and is executable.
TEST(CliMessages, TheReadmesSynopsesNameRealOptionsAndTools) {
  const fs::path d = scratch("readme");
  const std::string readme = text_of(fs::path(FF_SOURCE_DIR) / "README.md");
  int checked = 0;
  for (std::size_t b = readme.find("```sh\n"); b != std::string::npos;
       b = readme.find("```sh\n", b + 1)) {
    const std::size_t from = b + 6, to = readme.find("```", from);
    std::string text = readme.substr(from, to - from);
    for (std::size_t c = text.find("\\\n"); c != std::string::npos; c = text.find("\\\n", c))
      text.replace(c, 2, " ");  // continued lines joined
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);) {
      line = line.substr(0, line.find('#'));
      std::istringstream words(line);
      std::string first, sub;
      words >> first >> sub;
      if (first.rfind("tools/", 0) == 0) {
        const fs::path tool = fs::path(FF_SOURCE_DIR) / first;
        EXPECT_TRUE(fs::exists(tool)) << first;
        EXPECT_NE(fs::status(tool).permissions() & fs::perms::owner_exec, fs::perms::none) << first;
        continue;
      }
      if (first != "build/fiberflow") continue;
      ASSERT_EQ(run("--help", d, sub).status, 0) << sub;
      const std::string help = text_of(d / "stdout");
      for (const std::string& o : options_of(line)) {
        EXPECT_NE(help.find(o), std::string::npos) << sub << " " << o;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 30);  // the synopses were found
}
