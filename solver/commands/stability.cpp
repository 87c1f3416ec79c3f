// `fiberflow stability`: short torus runs over stiffness x dt x beta (the paper's coupling) and
// stiffness x dt (the implicit coupling, dt up to 64 times the paper's: past the advective CFL
// limit), each classified stable or unstable by the run's own blow-up detection, and the
// explicit boundary fitted to k dt^2 / h.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "solver/commands/run.hpp"
#include "solver/commands/tradeoff.hpp"
#include "solver/commands/trial.hpp"

namespace ff {
namespace {
namespace fs = std::filesystem;

struct grid_of_runs {
  int grid;
  std::vector<double> stiffness_factor, dt_factor, beta_over_dt, implicit_dt_factor;
  double time;  // each run lasts max(time, min_steps dt)
  int min_steps;
};

// beta = dt (the paper's) adds little at these dt: lam dt^2 times the fibers' spring constant
// is about 0.8 beta at 32^3 (46), so the implicit force bites from beta ~ 1000 dt.
grid_of_runs study(bool quick) {
  if (quick) return {16, {0.01, 0.1, 1}, {0.25, 1, 4}, {0, 1, 1000}, {1, 16}, 0.02, 20};
  std::vector<double> dts, idts;  // 1/4 to 16 (implicit: 64) times the paper's dt by sqrt(2)
  for (int i = -4; i <= 12; ++i) (i <= 8 ? dts : idts).push_back(std::pow(2.0, 0.5 * i));
  idts.insert(idts.begin(), dts.begin(), dts.end());
  return {32, {0.01, 0.03, 0.1, 0.3, 1, 3, 10}, dts, {0, 1, 100, 1000, 10000}, idts, 0.0625, 40};
}

// Least squares of log dt_max = a + b log k over the stiffnesses where beta = 0 has a boundary
// (the largest dt that runs, below the smallest that fails). Theory: k dt^2 / h = C, b = -1/2.
nlohmann::json fit_boundary(const nlohmann::json& runs, double h) {
  std::vector<std::pair<double, double>> pts;  // (log k, log dt_max)
  std::vector<double> ks;
  for (const auto& r : runs) ks.push_back(r["stiffness"]);
  std::sort(ks.begin(), ks.end()), ks.erase(std::unique(ks.begin(), ks.end()), ks.end());
  for (double k : ks) {
    double ok = 0, bad = INFINITY;
    for (const auto& r : runs)
      if (r["stiffness"] == k && r["beta"] == 0.0 && r.value("coupling", "paper") == "paper") {
        const double dt = r["dt"];
        if (r["status"] == "ok")
          ok = std::max(ok, dt);
        else
          bad = std::min(bad, dt);
      }
    if (ok > 0 && bad < INFINITY && ok < bad)
      pts.push_back({std::log(k), std::log(std::sqrt(ok * bad))});  // mid-way, geometrically
  }
  nlohmann::json f = {{"points", pts.size()}, {"h", h}};
  if (pts.size() < 2) return f;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double m = double(pts.size());
  for (auto [x, y] : pts) sx += x, sy += y, sxx += x * x, sxy += x * y;
  const double b = (m * sxy - sx * sy) / (m * sxx - sx * sx), a = (sy - b * sx) / m;
  double c = 0;  // C of k dt^2 / h = C, geometric mean over the boundary points
  for (auto [x, y] : pts) c += (x + 2 * y - std::log(h)) / m;
  f["exponent"] = b, f["intercept"] = a, f["C"] = std::exp(c);
  f["boundary"] = nlohmann::json::array();
  for (auto [x, y] : pts)
    f["boundary"].push_back({{"stiffness", std::exp(x)}, {"dt", std::exp(y)}});
  return f;
}

// One cell: the torus at stiffness kf k, dt df dt_paper, beta bf dt (the paper's coupling; the
// implicit coupling: its default beta, bf = -1).
nlohmann::json stability_run(const study_options& o, const scene& sc, const grid_of_runs& g,
                             const std::string& coupling, double kf, double df, double bf,
                             const fs::path& out) {
  const double dt0 = scene::paper_dt(g.grid);
  const double k = kf * sc.torus.stiffness, dt = df * dt0, beta = bf * dt;
  const int steps = std::max(g.min_steps, int(std::ceil(g.time / dt - 1e-9)));
  std::vector<std::string> a = {
      o.scene,        "--steps", std::to_string(steps), "--threads", std::to_string(o.threads),
      "--diag-every", "1000000"};
  if (!o.schedule.empty()) a.insert(a.end(), {"--schedule", o.schedule});
  for (const std::string& s : o.sets) a.insert(a.end(), {"--set", s});
  for (const std::string& s : {"grid=" + std::to_string(g.grid), "dt=" + exact(dt),
                               "torus.stiffness=" + exact(k), "coupling=" + coupling})
    a.insert(a.end(), {"--set", s});
  a.insert(a.end(), {"--set", "beta=" + (bf >= 0 ? exact(beta) : std::string("1"))});
  const std::string id = "k" + exact(kf) + "_dt" + exact(df) +
                         (bf >= 0 ? "_beta" + exact(bf) : std::string("_implicit"));
  const trial_result t = run_trial(a, out / "runs" / id);
  nlohmann::json r = {{"stiffness", k},
                      {"stiffness_factor", kf},
                      {"dt", dt},
                      {"dt_factor", df},
                      {"coupling", coupling},
                      {"beta", bf >= 0 ? beta : 1.0},
                      {"beta_over_dt", bf >= 0 ? bf : 1.0 / dt},
                      {"status", trial_status(t)},
                      {"exit_status", t.exit_status},
                      {"steps", steps}};
  const bool s = t.summary.is_object();
  r["steps_survived"] = s ? t.summary.value("steps_completed", 0) : 0;
  if (s && t.summary.contains("failed_step"))
    r["failed_step"] = t.summary["failed_step"], r["reason"] = t.summary.value("message", "");
  if (s && t.summary.contains("krylov_iterations"))
    r["krylov_iterations"] = t.summary["krylov_iterations"];
  std::cerr << "stability: " << id << ": " << r["status"].get<std::string>() << "\n";
  return r;
}

}  // namespace

int stability_command(const study_options& o) {
  return on_this_rank([&] {
    if (o.threads < 1) throw input_error("--threads must be >= 1");
    streamed_schedule(o.schedule);
    const scene sc = load_scene(o.scene, o.sets);
    if (sc.kind != "torus")
      throw input_error(
          "stability takes a torus scene (it varies torus.stiffness and measures the chambers): "
          "for a fibers scene, run it at the dt and beta to try (fiberflow run ... --set dt=...)");
    const fs::path out =
        o.out.empty() ? fs::path("out") / (sc.name + "-stability") : fs::path(o.out);
    fs::create_directories(out);
    const grid_of_runs g = study(o.quick);
    const double dt0 = scene::paper_dt(g.grid);
    if (o.coupling != "both" && o.coupling != "paper" && o.coupling != "implicit")
      throw input_error("--coupling must be paper, implicit or both");
    nlohmann::json runs = nlohmann::json::array();
    for (const char* coupling : {"paper", "implicit"}) {
      const bool imp = coupling[0] == 'i';
      if (o.coupling != "both" && o.coupling != coupling) continue;
      for (double kf : g.stiffness_factor)
        for (double df : imp ? g.implicit_dt_factor : g.dt_factor)
          for (double bf : imp ? std::vector<double>{-1} : g.beta_over_dt)
            runs.push_back(stability_run(o, sc, g, coupling, kf, df, bf, out));
    }
    const nlohmann::json fit = fit_boundary(runs, 1.0 / g.grid);
    std::ofstream(out / "stability.json")
        << runs.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    std::ofstream(out / "stability_fit.json")
        << nlohmann::json({{"grid", g.grid},
                           {"paper_dt", dt0},
                           {"calibrated_stiffness", sc.torus.stiffness},
                           {"explicit_boundary", fit}})
               .dump(1, ' ', false, nlohmann::json::error_handler_t::replace)
        << "\n";
    draw_with("plot_stability.py", out);
    std::cout << "stability: " << runs.size() << " runs in " << (out / "stability.json");
    if (fit.contains("exponent"))
      std::cout << "; explicit boundary dt_max ~ k^" << fit["exponent"].get<double>()
                << " (theory -0.5), k dt^2 / h = " << fit["C"].get<double>();
    std::cout << "\n";
    return int(exit_ok);
  });
}

}  // namespace ff
