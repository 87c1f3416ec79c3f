// A corpus of broken scenes and fiber files: each ends with status 2, one line on stderr naming
// the problem, that line in DIR/error.txt and nothing else in DIR; none crashes or hangs.
#include <gtest/gtest.h>

#include <algorithm>

#include "tests/cli_util.hpp"

namespace {

struct broken {
  const char* name;
  std::string scene;  // the scene file's text
  std::string csv;    // fibers.csv beside it, if not empty
  const char* says;   // a piece of the expected message
};

const std::string ring_fibers =
    "[[fibers]]\nfile = \"fibers.csv\"\nlaw = \"linear\"\nstiffness = 1.0\nspacing = 0.03\n";
const std::string ring_csv =
    "fiber,x,y,z\n0,0.7,0.5,0.5\n0,0.5,0.7,0.5\n0,0.3,0.5,0.5\n0,0.5,0.3,0.5\n";

std::vector<broken> corpus() {
  return {
      {"truncated toml", "grid = ", "", "scene.toml:2"},
      {"unclosed table", "[fluid\nmu = 1\n", "", "scene.toml:2"},
      {"binary garbage",
       std::string("\x7f"
                   "ELF\x02\x01\x01\0\0",
                   9),
       "", "scene.toml"},
      {"odd grid", "grid = 31\n", "", "grid must be even"},
      {"tiny grid", "grid = 6\n", "", "grid must be even and >= 8"},
      {"negative grid", "grid = -4\n", "", "grid must be even"},
      {"grid of wrong type", "grid = \"x\"\n", "", "must be an integer"},
      {"fractional grid", "grid = 32.5\n", "", "must be an integer"},
      {"huge grid", "grid = 100000\n", "", "grid must be <= 1024"},
      {"grid beyond memory", "grid = 1024\n", "", "GiB"},
      {"zero steps", "steps = 0\n", "", "steps"},
      {"negative steps", "steps = -1\n", "", "steps"},
      {"zero dt", "dt = 0.0\n", "", "dt must be > 0"},
      {"negative dt", "dt = -0.001\n", "", "dt must be > 0"},
      {"nan dt", "dt = nan\n", "", "dt must be > 0"},
      {"inf dt", "dt = inf\n", "", "dt must be > 0"},
      {"negative beta", "beta = -1.0\n", "", "beta must be >= 0"},
      {"negative viscosity", "[fluid]\nmu = -1.0\n", "", "fluid.mu must be > 0"},
      {"nan density", "[fluid]\nrho = nan\n", "", "fluid.rho must be > 0"},
      {"zero density", "[fluid]\nrho = 0.0\n", "", "fluid.rho must be > 0"},
      {"unknown kernel", "kernel = \"gauss9\"\n", "", "unknown kernel 'gauss9'"},
      {"misspelt key", "[fluid]\nmhu = 0.1\n", "", "did you mean 'fluid.mu'"},
      {"unknown top key", "gird = 32\n", "", "did you mean 'grid'"},
      {"unknown law", "[torus]\nlaw = \"hooke\"\n", "", "hooke"},
      {"negative stiffness", "[torus]\nstiffness = -5.0\n", "", "stiffness must be > 0"},
      {"rest length out of range", "[torus]\nrest_length = 2.5\n", "", "rest_length"},
      {"torus outside the box", "[torus]\nmajor_radius = 0.6\n", "", "major_radius"},
      {"amplitude too large", "[torus]\namplitude = 1.5\n", "", "amplitude"},
      {"zero newton tolerance", "[newton]\ntol = 0.0\n", "", "newton.tol must be > 0"},
      {"zero newton iterations", "[newton]\nmax_iter = 0\n", "", "newton.max_iter"},
      {"unknown scene kind", "scene = \"sphere\"\n", "", "unknown scene 'sphere'"},
      {"missing fiber file",
       "[[fibers]]\nfile = \"/nonexistent.csv\"\nlaw = \"linear\"\nstiffness = 1\nspacing = 0.01\n",
       "", "not found"},
      {"fibers without a law",
       "[[fibers]]\nfile = \"fibers.csv\"\nstiffness = 1.0\nspacing = 0.03\n", ring_csv,
       "needs keys law"},
      {"csv with a wrong header", ring_fibers, "id,x,y,z\n0,0.5,0.5,0.5\n", "fibers.csv:1"},
      {"csv with a word for a number", ring_fibers, "fiber,x,y,z\n0,0.7,abc,0.5\n", "fibers.csv:2"},
      {"csv with a nan", ring_fibers, "fiber,x,y,z\n0,0.7,0.5,0.5\n0,nan,0.7,0.5\n",
       "fibers.csv:3"},
      {"csv with an inf", ring_fibers, "fiber,x,y,z\n0,0.7,0.5,0.5\n0,0.5,inf,0.5\n",
       "fibers.csv:3"},
      {"csv with a short line", ring_fibers, "fiber,x,y,z\n0,0.7,0.5\n", "fibers.csv:2"},
      {"csv with no points", ring_fibers, "fiber,x,y,z\n", "fibers.csv"},
      {"fiber of one point", ring_fibers, "fiber,x,y,z\n0,0.5,0.5,0.5\n", "fibers.csv"},
      {"duplicate points", ring_fibers,
       "fiber,x,y,z\n0,0.7,0.5,0.5\n0,0.7,0.5,0.5\n0,0.3,0.5,0.5\n", "fibers.csv:3"},
      {"point outside the box", ring_fibers,
       "fiber,x,y,z\n0,0.7,0.5,0.5\n0,1.5,0.7,0.5\n0,0.3,0.5,0.5\n", "fibers.csv:3"},
      {"empty csv", ring_fibers, "", "fibers.csv"},
  };
}

TEST(Inputs, EveryBrokenInputEndsWithStatusTwoAndOneLine) {
  const auto all = corpus();
  ASSERT_GE(all.size(), 30u);
  int i = 0;
  for (const broken& b : all) {
    const fs::path d = scratch("corpus_" + std::to_string(i++));
    const bool has_steps = b.scene.find("steps") != std::string::npos;
    write(d / "scene.toml", (has_steps || b.scene[0] == '\x7f' ? "" : "steps = 2\n") + b.scene);
    if (!b.csv.empty() || b.scene == ring_fibers) write(d / "fibers.csv", b.csv);
    const fs::path out = d / "out";
    const result r = run("--quiet --out " + out.string() + " " + (d / "scene.toml").string(), d);
    EXPECT_EQ(r.status, 2) << b.name << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << b.name << ": " << r.err;
    EXPECT_EQ(r.err.rfind("fiberflow: error: ", 0), 0u) << b.name << ": " << r.err;
    EXPECT_NE(r.err.find(b.says), std::string::npos)
        << b.name << ": '" << b.says << "' not in " << r.err;
    std::vector<std::string> files;
    if (fs::exists(out))
      for (const auto& e : fs::directory_iterator(out)) files.push_back(e.path().filename());
    EXPECT_EQ(files, std::vector<std::string>{"error.txt"}) << b.name;
  }
}

}  // namespace
