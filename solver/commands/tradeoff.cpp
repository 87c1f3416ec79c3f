// `fiberflow tradeoff`: each configuration to the comparison time in a child process, its
// velocity against a finer reference, its cost; the Pareto front of error against seconds.
#include "solver/commands/tradeoff.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "solver/commands/run.hpp"
#include "solver/commands/trial.hpp"
#include "solver/output/field.hpp"

namespace ff {
namespace {
namespace fs = std::filesystem;

const double comparison_time = 44.0 / 4096;  // the paper's: 44 steps at 64^3

struct config {
  int grid;
  std::string precision, scaling, kernel;  // scaling: "h^2" (the paper's) or "h"
  double beta_over_dt;                     // 1: the paper's beta = dt
  std::string interaction = "paper";       // or "divfree" (its kernel: bspline3)
  std::string coupling = "paper";          // or "implicit" (its own beta, 1)
  double dt_factor = 1;                    // times the scaling's dt
  // The scaling's dt (2^-12 at 64^3) times dt_factor, shortened where needed to reach the time
  // in whole steps.
  int steps() const {
    const double r = 64.0 / grid, base = scaling == "h^2" ? r * r / 4096 : r / 4096;
    return int(std::ceil(comparison_time / (base * dt_factor) - 1e-9));
  }
  bool paper() const { return coupling == "paper"; }
  double dt() const { return comparison_time / steps(); }
  std::vector<std::string> args(const study_options& o) const {
    std::vector<std::string> a = {o.scene,
                                  "--precision",
                                  precision,
                                  "--steps",
                                  std::to_string(steps()),
                                  "--threads",
                                  std::to_string(o.threads),
                                  "--save-velocity"};
    if (!o.schedule.empty()) a.insert(a.end(), {"--schedule", o.schedule});
    for (const std::string& s : o.sets) a.insert(a.end(), {"--set", s});
    for (const std::string& s :
         {"grid=" + std::to_string(grid), "dt=" + exact(dt()), "kernel=" + kernel,
          "interaction=" + interaction, "coupling=" + coupling})
      a.insert(a.end(), {"--set", s});
    a.insert(a.end(), {"--set", "beta=" + (paper() ? exact(beta_over_dt * dt()) : "1")});
    return a;
  }
  std::string id() const {
    return std::to_string(grid) + "_" + precision + "_dt" + (scaling == "h" ? "h" : "h2") + "_" +
           kernel + "_beta" + exact(beta_over_dt) +
           (interaction == "paper" ? "" : "_" + interaction) +
           (paper() ? "" : "_implicit_x" + exact(dt_factor));
  }
};

std::vector<config> configurations(bool quick) {
  const std::vector<int> grids =
      quick ? std::vector<int>{16, 32} : std::vector<int>{32, 48, 64, 96, 128};
  std::vector<config> c;
  for (int n : grids)
    for (const char* p : {"double", "float"})
      for (const char* s : {"h^2", "h"})
        for (const char* k : {"cosine", "peskin4"})
          if (n != 64 || s[1] == '^') c.push_back({n, p, s, k, 1.0});  // at 64^3 h = h^2's dt
  const std::vector<int> beta_grids = quick ? grids : std::vector<int>{32, 64, 128};
  for (int n : beta_grids)
    for (double b : {4.0, 16.0}) c.push_back({n, "double", "h^2", "cosine", b});
  for (int n : grids)  // the divergence-free interaction (docs/volume.md) at the paper's dt
    for (const char* p : {"double", "float"})
      c.push_back({n, p, "h^2", "bspline3", 1.0, "divfree"});
  return c;
}

// The implicit coupling (docs/implicit.md) at 1 to 16 times the paper's dt (up to the advective
// CFL number ~0.3 at 128^3), with the paper's interaction and with the divergence-free pair
// (docs/volume.md: no leak and the long step at once).
std::vector<config> implicit_configurations(bool quick) {
  const std::vector<int> grids =
      quick ? std::vector<int>{16, 32} : std::vector<int>{32, 64, 96, 128};
  const std::vector<double> factors =
      quick ? std::vector<double>{1, 4} : std::vector<double>{1, 4, 16};
  std::vector<config> c;
  for (int n : grids)
    for (double f : factors)
      c.push_back({n, "double", "h^2", "cosine", 1.0, "paper", "implicit", f});
  for (int n : quick ? grids : std::vector<int>{64, 96, 128})
    for (double f : factors)
      c.push_back({n, "double", "h^2", "bspline3", 1.0, "divfree", "implicit", f});
  return c;
}

// A run is on the Pareto front when no run costs less and errs less or as little.
void mark_pareto(nlohmann::json& runs) {
  for (auto& r : runs) {
    bool front = r["status"] == "ok";
    for (const auto& q : runs)
      if (front && &q != &r && q["status"] == "ok" && q["seconds"] <= r["seconds"] &&
          q["error_L2"] <= r["error_L2"] &&
          (q["seconds"] < r["seconds"] || q["error_L2"] < r["error_L2"]))
        front = false;
    r["pareto"] = front;
  }
}

nlohmann::json run_config(const config& c, const study_options& o, const fs::path& out,
                          const velocity_field& ref) {
  const trial_result t = run_trial(c.args(o), out / "runs" / c.id());
  nlohmann::json r = {{"id", c.id()},
                      {"grid", c.grid},
                      {"precision", c.precision},
                      {"dt", c.dt()},
                      {"dt_scaling", c.scaling},
                      {"steps", c.steps()},
                      {"kernel", c.kernel},
                      {"interaction", c.interaction},
                      {"coupling", c.coupling},
                      {"dt_factor", c.dt_factor},
                      {"beta", c.paper() ? c.beta_over_dt * c.dt() : 1.0},
                      {"beta_over_dt", c.paper() ? c.beta_over_dt : 1.0 / c.dt()},
                      {"status", trial_status(t)},
                      {"peak_rss_mb", t.peak_rss_mb}};
  // The median step times the steps: one slow step of a busy machine does not count.
  r["seconds"] =
      t.summary.is_object() ? t.summary["seconds_per_step"].value("median", 0.0) * c.steps() : 0.0;
  r["error_L2"] = r["error_max"] = nullptr;
  if (t.summary.is_object() && t.summary.contains("failed_step"))
    r["failed_step"] = t.summary["failed_step"];
  r["volume_loss"] = nullptr;  // max |relative change| of the chambers (a torus scene)
  if (t.exit_status == 0 && t.summary.is_object() && t.summary["volume_change"].is_object() &&
      !t.summary["volume_change"].empty()) {  // (a scene with no chambers: none, not 0)
    double m = 0;
    for (const auto& [k, v] : t.summary["volume_change"].items())
      if (v.is_number()) m = std::max(m, std::abs(v.get<double>()));
    r["volume_loss"] = m;
  }
  const fs::path v = out / "runs" / c.id() / "velocity.npy";
  if (t.exit_status == 0 && fs::exists(v)) {
    const rel_norms e = relative_difference(load_velocity(v), ref);
    r["error_L2"] = e.L2, r["error_max"] = e.Max;
    fs::remove(v);
  }
  return r;
}

void write_md(const nlohmann::json& runs, const nlohmann::json& ref, const fs::path& file) {
  std::ofstream md(file);
  md << "# Speed against accuracy\n\nEvery run to t = " << comparison_time
     << " (the paper's comparison time). Error: |u - u_ref| / |u_ref| on the run's nodes (L2 "
        "and Max), u_ref trilinear from the reference (exact at shared nodes). Reference: "
     << ref["grid"].get<int>() << "^3, double, cosine kernel, dt " << ref["dt"].get<double>()
     << ", beta = dt (" << ref["seconds"].get<double>() << " s).\n\n"
     << "| grid | precision | dt (scaling) | kernel | interaction | coupling | beta/dt | seconds | "
        "peak RSS MB | error L2 | error Max | volume loss | status | Pareto |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  const auto num = [](const nlohmann::json& v) {
    return v.is_number() ? readable(v.get<double>()) : std::string("-");
  };
  for (const auto& r : runs) {
    md << "| " << r["grid"] << " | " << r["precision"].get<std::string>() << " | "
       << r["dt"].get<double>() << " (" << r["dt_scaling"].get<std::string>() << ") | "
       << r["kernel"].get<std::string>() << " | " << r.value("interaction", "paper") << " | "
       << r.value("coupling", "paper") << " | " << r["beta_over_dt"] << " | "
       << r["seconds"].get<double>() << " | " << r["peak_rss_mb"].get<double>() << " | "
       << num(r["error_L2"]) << " | " << num(r["error_max"]) << " | "
       << num(r.value("volume_loss", nlohmann::json())) << " | " << r["status"].get<std::string>()
       << " | " << (r["pareto"] ? "yes" : "") << " |\n";
  }
}

}  // namespace

std::string default_tradeoff_dir(const std::string& scene, const std::vector<std::string>& sets) {
  return (fs::path("out") / (load_scene(scene, sets).name + "-tradeoff")).string();
}

int tradeoff_command(const study_options& o) {
  return on_this_rank([&] {
    if (o.threads < 1) throw input_error("--threads must be >= 1");
    streamed_schedule(o.schedule);
    const fs::path out =
        o.out.empty() ? fs::path(default_tradeoff_dir(o.scene, o.sets)) : fs::path(o.out);
    load_scene(o.scene, o.sets);  // bad input stops here, before any run
    std::vector<config> cs;
    if (o.coupling != "implicit") cs = configurations(o.quick);
    if (o.coupling != "paper")
      for (const config& c : implicit_configurations(o.quick)) cs.push_back(c);
    if (o.list) {  // what a study of these options runs, as tradeoff.json's "id"s
      for (const config& c : cs) std::cout << c.id() << "\n";
      return int(exit_ok);
    }
    fs::create_directories(out);
    const config rc{o.quick ? 64 : 256, "double", "h^2", "cosine", 1.0};
    std::cerr << "tradeoff: reference " << rc.id() << " (" << rc.steps() << " steps)\n";
    const trial_result t = run_trial(rc.args(o), out / "reference");
    if (t.exit_status != 0)
      throw std::runtime_error("the reference run failed: " + trial_status(t) + " (see " +
                               (out / "reference" / "run.log").string() + ")");
    const velocity_field ref = load_velocity(out / "reference" / "velocity.npy");
    const nlohmann::json rj = {{"grid", rc.grid},
                               {"dt", rc.dt()},
                               {"steps", rc.steps()},
                               {"seconds", t.summary.value("wall_seconds", 0.0)},
                               {"peak_rss_mb", t.peak_rss_mb},
                               {"time", comparison_time}};
    nlohmann::json runs = nlohmann::json::array();
    for (const config& c : cs) {
      runs.push_back(run_config(c, o, out, ref));
      std::cerr << "tradeoff: " << c.id() << ": " << runs.back()["status"].get<std::string>()
                << ", " << runs.back()["seconds"].get<double>() << " s\n";
    }
    mark_pareto(runs);
    std::ofstream(out / "tradeoff.json")
        << runs.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    std::ofstream(out / "reference.json")
        << rj.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    write_md(runs, rj, out / "tradeoff.md");
    draw_with("plot_tradeoff.py", out);
    std::cout << "tradeoff: " << runs.size() << " configurations in " << (out / "tradeoff.json")
              << "\n";
    return int(exit_ok);
  });
}

nlohmann::json pick_configuration(const nlohmann::json& runs, double tol, std::string& why) {
  const nlohmann::json* best = nullptr;
  int below = 0;
  double closest = INFINITY;
  for (const auto& r : runs) {
    if (r.value("status", "") != "ok" || !r["error_L2"].is_number()) continue;
    closest = std::min(closest, r["error_L2"].get<double>());
    if (r["error_L2"].get<double>() > tol) continue;
    ++below;
    if (!best || r["seconds"].get<double>() < (*best)["seconds"].get<double>()) best = &r;
  }
  if (!best)
    throw input_error("no configuration of the tradeoff data reaches error " + readable(tol) +
                      " (the smallest is " + readable(closest) + ")");
  const auto& b = *best;
  why = "grid " + std::to_string(b["grid"].get<int>()) + ", " + b["precision"].get<std::string>() +
        ", dt " + readable(b["dt"].get<double>()) + " (proportional to " +
        b["dt_scaling"].get<std::string>() + "), " + b["kernel"].get<std::string>() + " kernel, " +
        b.value("interaction", "paper") + " interaction, " + b.value("coupling", "paper") +
        " coupling, beta = " + readable(b["beta_over_dt"].get<double>()) + " dt: error_L2 " +
        readable(b["error_L2"].get<double>()) + " in " + readable(b["seconds"].get<double>()) +
        " s, the cheapest of " + std::to_string(below) + " configurations within " + readable(tol) +
        " (of " + std::to_string(runs.size()) + ")";
  return b;
}

// --tolerance E: the cheapest configuration of the tradeoff data within E, as overrides.
// Runs the tradeoff first when its data are absent; returns its exit status if it fails.
int apply_tolerance(run_options& o) {
  if (!(o.tolerance > 0)) throw input_error("--tolerance must be > 0");
  const fs::path dir =
      o.tradeoff_dir.empty() ? default_tradeoff_dir(o.scene, o.sets) : o.tradeoff_dir;
  if (!fs::exists(dir / "tradeoff.json")) {
    if (const slabs* w = slabs::world(); w && w->size() > 1)
      throw input_error("--tolerance under mpirun needs the tradeoff data, and " +
                        (dir / "tradeoff.json").string() +
                        " is not there: run `fiberflow tradeoff` on the scene first, without "
                        "mpirun (the study runs its configurations in one process)");
    std::cerr << "fiberflow: no tradeoff data in " << dir
              << ": running `fiberflow tradeoff` first\n";
    study_options so;
    so.scene = o.scene, so.sets = o.sets, so.out = dir.string();
    so.threads = o.threads > 0 ? o.threads : 2;
    if (const int rc = tradeoff_command(so)) return rc;
  }
  const nlohmann::json runs =
      nlohmann::json::parse(std::ifstream(dir / "tradeoff.json"), nullptr, false);
  if (!runs.is_array())
    throw input_error((dir / "tradeoff.json").string() + " is not a list of runs");
  std::string why;
  const nlohmann::json c = pick_configuration(runs, o.tolerance, why);
  o.chosen = "tolerance " + readable(o.tolerance) + ": " + why;
  if (io_root()) std::cout << "fiberflow: " << o.chosen << "\n";
  for (const std::string& s :
       {"grid=" + std::to_string(c["grid"].get<int>()), "dt=" + exact(c["dt"].get<double>()),
        "beta=" + exact(c["beta"].get<double>()), "kernel=" + c["kernel"].get<std::string>(),
        "interaction=" + c.value("interaction", "paper"),
        "coupling=" + c.value("coupling", "paper")})
    o.sets.push_back(s);
  o.precision = c["precision"].get<std::string>();
  return 0;
}

}  // namespace ff
