// `fiberflow converge`: a scene at successive grids to one physical time, compared by injection
// (the paper's Tables I and II).
#include "solver/commands/converge.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "solver/commands/run.hpp"
#include "solver/output/field.hpp"
#include "solver/output/frames.hpp"
#include "solver/ranks/ib_solver.hpp"

namespace ff {
namespace {
namespace fs = std::filesystem;

struct snapshot {
  int n = 0, steps = 0;
  double dt = 0, seconds = 0;
  velocity_field v;
  std::vector<double> px, py, pz;  // the initial fiber points
};

// Also writes DIR/planes_<n>.npy and DIR/fibers_<n>.npy (solver/output/frames.hpp) for Figs. 4
// and 5.
snapshot run_to(const converge_options& o, int n, const fs::path& out) {
  std::vector<std::string> sets = o.sets;
  sets.push_back("grid=" + std::to_string(n));
  const scene sc = load_scene(o.scene, sets);
  const double time = o.time;
  const auto init = scene_fibers(sc);
  check_memory(sc, sizeof(double), init);
  snapshot s;
  s.n = n, s.dt = sc.dt_or_default();
  s.steps = int(std::llround(time / s.dt));
  if (s.steps < 1 || std::abs(s.steps * s.dt - time) > 1e-9 * time)
    throw input_error("--time " + std::to_string(time) + " is not a whole number of steps of " +
                      std::to_string(s.dt) + " at grid " + std::to_string(n));
  for (const auto& g : init)
    s.px.insert(s.px.end(), g.x.begin(), g.x.end()),
        s.py.insert(s.py.end(), g.y.begin(), g.y.end()),
        s.pz.insert(s.pz.end(), g.z.begin(), g.z.end());
  ib_solver<double> solver(scene_config(sc, true, streamed_schedule(o.schedule)), init);
  solver.want(false, false, true);  // the pressure for the planes written at the end
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < s.steps; ++i)
    if (solver.step() < 0)
      throw std::runtime_error("Newton failed at step " + std::to_string(i + 1) + " of grid " +
                               std::to_string(n));
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_planes(out / ("planes_" + std::to_string(n) + ".npy"), solver);
  write_fiber_points(out / ("fibers_" + std::to_string(n) + ".npy"), solver);
  s.v = unpadded_velocity(solver);
  for (double x : s.v.u)
    if (!std::isfinite(x))
      throw std::runtime_error("non-finite velocity at grid " + std::to_string(n));
  return s;
}

// Coarse nodes within `width` of a fiber point (periodic), marked on an n^3 lattice.
std::vector<char> shell_mask(const snapshot& fine, int n, double width) {
  std::vector<char> m(size_t(n) * n * n, 0);
  const double h = 1.0 / n;
  const int r = int(std::ceil(width / h));
  for (size_t p = 0; p < fine.px.size(); ++p) {
    const double P[3] = {fine.px[p], fine.py[p], fine.pz[p]};
    const int c[3] = {int(std::floor(P[0] / h)), int(std::floor(P[1] / h)),
                      int(std::floor(P[2] / h))};
    for (int dk = -r; dk <= r + 1; ++dk)
      for (int dj = -r; dj <= r + 1; ++dj)
        for (int di = -r; di <= r + 1; ++di) {
          const int I[3] = {c[0] + di, c[1] + dj, c[2] + dk};
          double d2 = 0;
          for (int a = 0; a < 3; ++a) d2 += (I[a] * h - P[a]) * (I[a] * h - P[a]);
          if (d2 <= width * width)
            m[wrap(I[0], n) + size_t(n) * (wrap(I[1], n) + size_t(n) * wrap(I[2], n))] = 1;
        }
  }
  return m;
}

// Relative differences |u_N - u_2N| / |u_2N| by injection, over the nodes not cut out.
nlohmann::json compare(const snapshot& a, const snapshot& b, const std::vector<char>* cut) {
  const rel_norms r = relative_difference(a.v, b.v, cut);
  return {{"pair", {a.n, b.n}}, {"L1", r.L1}, {"L2", r.L2}, {"Max", r.Max}};
}

// The pair rows, then a ratio row for each two successive pair rows. width > 0: the nodes
// within width of an initial fiber point (of the finest grid) are cut out.
nlohmann::json table(const std::vector<snapshot>& s, double width) {
  nlohmann::json rows = nlohmann::json::array();
  for (size_t g = 0; g + 1 < s.size(); ++g) {
    const std::vector<char> cut =
        width > 0 ? shell_mask(s.back(), s[g].n, width) : std::vector<char>();
    rows.push_back(compare(s[g], s[g + 1], width > 0 ? &cut : nullptr));
  }
  const size_t pairs = rows.size();
  for (size_t r = 0; r + 1 < pairs; ++r) {
    nlohmann::json q = {{"ratio", true}, {"pairs", {rows[r]["pair"], rows[r + 1]["pair"]}}};
    for (const char* k : {"L1", "L2", "Max"})
      q[k] = rows[r + 1][k].get<double>() / rows[r][k].get<double>();
    rows.push_back(q);
  }
  return rows;
}

void write_md(const nlohmann::json& j, const fs::path& file) {
  std::ofstream md(file);
  md << "# Convergence at t = " << j["time"].get<double>() << " (grids";
  for (int n : j["grids"]) md << " " << n;
  md << ")\n\nRelative differences of the velocity by injection, |u_N - u_2N| / |u_2N|; norms "
        "of the difference's magnitude: L1 = sum |.| h^3, L2 = sqrt(sum |.|^2 h^3), Max.\n";
  for (const char* t : {"table1", "table2"}) {
    md << "\n## " << (t[5] == '1' ? "Table I: the whole domain" : "Table II: the shell cut out")
       << "\n\n| | L1 | L2 | Max |\n|---|---|---|---|\n";
    for (const auto& r : j[t]) {
      md << "| "
         << (r.contains("ratio") ? std::string("ratio")
                                 : std::to_string(r["pair"][0].get<int>()) + " vs " +
                                       std::to_string(r["pair"][1].get<int>()));
      for (const char* k : {"L1", "L2", "Max"}) md << " | " << r[k].get<double>();
      md << " |\n";
    }
  }
  md << "\nShell (Table II): " << j["shell"].get<std::string>() << "\n\nPaper (Peskin & McQueen "
     << "1989): Table I 0.451 / 0.607 / 0.887, 0.192 / 0.285 / 0.587, ratio 0.426 / 0.470 / "
        "0.662; Table II 0.243 / 0.309 / 0.696, 0.062 / 0.079 / 0.155, ratio 0.255 / 0.256 / "
        "0.223.\n";
}

}  // namespace

int converge_command(const converge_options& o) {
  fs::path out = o.out;
  return on_this_rank([&] {
    if (o.grids.size() < 2) throw input_error("--grids needs at least two grids");
    for (int n : o.grids)
      if (n < 8 || n % 2 || n > 1024)
        throw input_error("--grids values must be even, 8 to 1024, got " + std::to_string(n));
    for (size_t g = 0; g + 1 < o.grids.size(); ++g)
      if (o.grids[g + 1] != 2 * o.grids[g])
        throw input_error("--grids must double from one grid to the next (injection)");
    if (!(o.time > 0)) throw input_error("--time must be > 0");
    if (o.threads < 0) throw input_error("--threads must be >= 1");
    streamed_schedule(o.schedule);
    if (o.threads > 0) omp_set_num_threads(o.threads);
    if (out.empty()) out = fs::path("out") / "converge";
    fs::create_directories(out);
    fs::remove(out / "error.txt");  // an earlier run's reason is not this one's
    std::vector<snapshot> s;
    try {
      for (int n : o.grids) {
        s.push_back(run_to(o, n, out));
        std::cerr << "converge: grid " << n << ", " << s.back().steps << " steps of " << s.back().dt
                  << ", " << s.back().seconds << " s\n";
      }
    } catch (const input_error& e) {  // as run: the reason kept with what was made
      std::ofstream(out / "error.txt") << one_line(e.what()) << "\n";
      throw;
    }
    const double width = 3.0 / o.grids.front();
    nlohmann::json j;
    j["scene"] = o.scene, j["grids"] = o.grids, j["time"] = o.time;
    j["table1"] = table(s, 0);
    j["table2"] = table(s, width);
    j["shell"] = "nodes within 3 h of the coarsest grid (" + std::to_string(width) +
                 ") of an initial fiber point of the finest grid (either layer), cut out";
    for (const auto& x : s) {
      j["steps"][std::to_string(x.n)] = x.steps, j["dt"][std::to_string(x.n)] = x.dt;
      j["seconds"][std::to_string(x.n)] = x.seconds;
    }
    std::ofstream(out / "convergence.json")
        << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    write_md(j, out / "convergence.md");
    return int(exit_ok);
  });
}

}  // namespace ff
