// `fiberflow tradeoff`, `stability` and `run --tolerance`: the quick versions' files and keys,
// the Pareto front checked independently, blow-ups reported as such, the cheapest choice.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>

#include "tests/cli_util.hpp"

namespace {

const std::string torus = std::string(FF_SOURCE_DIR) + "/scenes/torus.toml";

nlohmann::json read_json(const fs::path& f) { return nlohmann::json::parse(std::ifstream(f)); }

// The number README.md gives where `re` (its one group the number) matches; -1 if nowhere. The
// quick studies' counts in the README are checked against the runs the program made.
int readme_count(const std::string& re) {
  std::ifstream f(std::string(FF_SOURCE_DIR) + "/README.md");
  const std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::smatch m;
  return std::regex_search(s, m, std::regex(re)) ? std::stoi(m[1]) : -1;
}

TEST(Study, QuickTradeoffHasEveryKeyAndATrueParetoFront) {
  const fs::path d = scratch("tradeoff");
  const result r = run(torus + " --quick --out " + (d / "t").string(), d, "tradeoff");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(d / "t" / "tradeoff.png"));
  EXPECT_TRUE(fs::exists(d / "t" / "tradeoff_volume.png"));
  const auto runs = read_json(d / "t" / "tradeoff.json");
  ASSERT_TRUE(runs.is_array());
  EXPECT_GE(runs.size(), 20u);
  EXPECT_EQ(
      readme_count(
          R"(`--quick`: grids 16 and 32 against a 64\^3 reference\s+\((\d+)\s+configurations)"),
      int(runs.size()));
  std::set<std::string> precisions, interactions;
  for (const auto& x : runs) {
    for (const char* k :
         {"grid", "precision", "dt", "kernel", "interaction", "beta", "seconds", "peak_rss_mb",
          "error_L2", "error_max", "volume_loss", "status", "pareto"})
      EXPECT_TRUE(x.contains(k)) << k;
    precisions.insert(x["precision"].get<std::string>());
    interactions.insert(x["interaction"].get<std::string>());
    if (x["status"] != "ok") continue;
    EXPECT_GT(x["peak_rss_mb"].get<double>(), 1.0);
    EXPECT_TRUE(std::isfinite(x["error_L2"].get<double>()));
    // Independently: on the front iff no other run is at least as cheap and as accurate, and
    // strictly better in one.
    bool dominated = false;
    for (const auto& y : runs)
      dominated |= y["status"] == "ok" && &y != &x && y["seconds"] <= x["seconds"] &&
                   y["error_L2"] <= x["error_L2"] &&
                   (y["seconds"] < x["seconds"] || y["error_L2"] < x["error_L2"]);
    EXPECT_EQ(x["pareto"].get<bool>(), !dominated) << x.dump();
  }
  std::set<std::string> ran;
  for (const auto& x : runs) ran.insert(x.value("id", ""));
  run(torus + " --quick --list", d, "tradeoff");
  std::ifstream listed(d / "stdout");
  std::set<std::string> want;
  for (std::string line; std::getline(listed, line);) want.insert(line);
  EXPECT_EQ(ran, want);
  EXPECT_EQ(precisions, (std::set<std::string>{"double", "float"}));
  EXPECT_EQ(interactions, (std::set<std::string>{"paper", "divfree"}));
  // The divergence-free pair with the implicit coupling runs at 4x the paper's dt (it was
  // refused), and its error at 32^3 is below its own at 16^3.
  const auto pair = [&](int n) -> const nlohmann::json* {
    for (const auto& x : runs)
      if (x["interaction"] == "divfree" && x["coupling"] == "implicit" && x["grid"] == n &&
          x["dt_factor"] == 4.0)
        return &x;
    return nullptr;
  };
  ASSERT_TRUE(pair(16) && pair(32));
  ASSERT_EQ((*pair(32))["status"], "ok") << pair(32)->dump();
  EXPECT_LT((*pair(32))["error_L2"].get<double>(), (*pair(16))["error_L2"].get<double>());
  // The error falls with the grid: 32^3 against the 64^3 reference is better than 16^3.
  auto err = [&](int n) {
    for (const auto& x : runs)
      if (x["grid"] == n && x["precision"] == "double" && x["dt_scaling"] == "h^2" &&
          x["kernel"] == "cosine" && x["beta_over_dt"] == 1.0)
        return x["error_L2"].get<double>();
    return std::nan("");
  };
  EXPECT_LT(err(32), 0.5 * err(16));
}

// Every speed-accuracy chart in docs/ (a tradeoff.json beside its tradeoff.png) holds every
// configuration the program's full study runs (`tradeoff --list`): a method, coupling or grid
// added to the study without the charts redrawn fails here. The quick study's list is its
// runs' ids, too.
TEST(Study, TheChartsInDocsHoldEveryConfigurationTheStudyRuns) {
  const fs::path d = scratch("tradeoff_list");
  auto ids = [&](const std::string& opts) {
    const result r = run(torus + " --list" + opts, d, "tradeoff");
    EXPECT_EQ(r.status, 0) << r.err;
    std::ifstream f(d / "stdout");
    std::set<std::string> out;
    for (std::string line; std::getline(f, line);) out.insert(line);
    return out;
  };
  const std::set<std::string> full = ids(""), implicit = ids(" --coupling implicit");
  EXPECT_GE(full.size(), 70u);
  for (const std::string& i : implicit) EXPECT_TRUE(full.count(i)) << i;
  int charts = 0;
  for (const auto& e : fs::recursive_directory_iterator(fs::path(FF_SOURCE_DIR) / "docs")) {
    if (e.path().filename() != "tradeoff.json") continue;
    ++charts;
    EXPECT_TRUE(fs::exists(e.path().parent_path() / "tradeoff.png")) << e.path();
    std::set<std::string> have;
    for (const auto& x : read_json(e.path())) have.insert(x.value("id", ""));
    for (const std::string& i : full) EXPECT_TRUE(have.count(i)) << e.path() << " lacks " << i;
  }
  EXPECT_GE(charts, 1);
}

TEST(Study, QuickStabilityReportsEachBlowUpAsUnstable) {
  const fs::path d = scratch("stability");
  const result r = run(torus + " --quick --out " + (d / "s").string(), d, "stability");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(d / "s" / "stability.png"));
  const auto runs = read_json(d / "s" / "stability.json");
  EXPECT_EQ(readme_count(R"(`--quick`:\s+(\d+)\s+runs\s+at\s+16\^3)"), int(runs.size()));
  int ok = 0, unstable = 0;
  for (const auto& x : runs) {
    for (const char* k : {"stiffness", "dt", "beta", "status", "steps_survived"})
      EXPECT_TRUE(x.contains(k)) << k;
    if (x["status"] == "ok") {
      ++ok;
      EXPECT_EQ(x["steps_survived"], x["steps"]);
      EXPECT_EQ(x["exit_status"], 0);
    } else {
      ++unstable;
      EXPECT_EQ(x["status"], "unstable") << x.dump();  // never a crash
      EXPECT_EQ(x["exit_status"], 3);
      EXPECT_EQ(x["failed_step"].get<int>(), x["steps_survived"].get<int>() + 1);
      EXPECT_FALSE(x["reason"].get<std::string>().empty());
    }
  }
  EXPECT_GT(ok, 0);
  EXPECT_GT(unstable, 0);
}

// A made-up tradeoff table: the choice is the cheapest run within the tolerance, whatever its
// order in the file, and a tolerance no run meets is refused with status 2.
TEST(Study, ToleranceRunsTheCheapestConfigurationWithinIt) {
  const fs::path d = scratch("tolerance");
  auto row = [](int grid, const char* prec, double err, double sec, const char* status) {
    return nlohmann::json{{"grid", grid},        {"precision", prec},   {"dt", 1.0 / 1024},
                          {"dt_scaling", "h^2"}, {"kernel", "peskin4"}, {"beta", 1.0 / 1024},
                          {"beta_over_dt", 1.0}, {"seconds", sec},      {"peak_rss_mb", 10.0},
                          {"error_L2", err},     {"error_max", err},    {"status", status}};
  };
  const nlohmann::json runs = {row(32, "double", 0.05, 5, "ok"), row(16, "double", 0.5, 1, "ok"),
                               row(24, "float", 0.1, 3, "ok"),
                               row(16, "float", 0.08, 2, "unstable"),
                               row(32, "float", 0.08, 4, "ok")};
  fs::create_directories(d / "t");
  std::ofstream(d / "t" / "tradeoff.json") << runs.dump();
  const std::string base = torus + " --tradeoff " + (d / "t").string() + " --steps 2 --quiet";
  const result r = run(base + " --tolerance 0.2 --out " + (d / "a").string(), d);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto s = read_json(d / "a" / "summary.json");
  EXPECT_EQ(s["grid"], 24);
  EXPECT_EQ(s["precision"], "float");
  EXPECT_EQ(s["kernel"], "peskin4");
  EXPECT_NE(s["tolerance_choice"].get<std::string>().find("cheapest of 3"), std::string::npos)
      << s["tolerance_choice"];
  const result bad = run(base + " --tolerance 0.01 --out " + (d / "b").string(), d);
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("no configuration"), std::string::npos) << bad.err;
}

}  // namespace
