// The run command: set up the scene, step it, watch for blow-up, write what was measured.
#include "solver/run.hpp"

#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "solver/frames.hpp"
#include "solver/ib.hpp"
#include "solver/progress.hpp"
#include "solver/summary.hpp"

namespace ff {
namespace fs = std::filesystem;
namespace {

struct diag_row {
  int step;
  double t, ke, div, vout, vin, cfl, bump;
  int its;
};

// The torus layers' volumes and the bump amplitude, from a solver's group positions.
template <class T>
struct torus_probe {
  const scene& sc;
  const std::vector<group_init>& init;
  std::vector<double> x, y, z;
  void load(const fiber_group<T>& fg) {  // positions in double (no allocation after the first)
    x.assign(fg.X.x.begin(), fg.X.x.end()), y.assign(fg.X.y.begin(), fg.X.y.end());
    z.assign(fg.X.z.begin(), fg.X.z.end());
  }
  // The bump every step (the period needs its whole series); the volumes on full rows only.
  void measure(ib_solver<T>& s, diag_row& r, bool full) {
    r.vout = r.vin = r.bump = NAN;
    if (sc.kind != "torus") return;
    const auto& groups = s.fibers();
    const int ld0 = groups[0].X.ld, ld1 = groups[1].X.ld;
    load(groups[0]);
    r.bump = bump_amplitude(sc.torus, init[0], x.data(), y.data(), z.data(), ld0);
    if (!full) return;
    r.vout = layer_volume(init[0], x.data(), y.data(), z.data(), ld0);
    load(groups[1]);
    r.vin = layer_volume(init[1], x.data(), y.data(), z.data(), ld1);
  }
};

void write_row(std::ofstream& f, const diag_row& r) {
  auto num = [&](double v) {
    if (std::isnan(v))
      f << ",";
    else
      f << "," << v;
  };
  f << r.step;
  num(r.t), num(r.ke), num(r.div), num(r.vout), num(r.vin), num(r.vout - r.vin);
  f << "," << r.its;
  num(r.cfl), num(r.bump);
  f << "\n";
}

double rel_change(double a, double b) { return (b - a) / a; }

}  // namespace

void check_memory(const scene& sc, std::size_t elem, const std::vector<group_init>& init) {
  size_t points = 0;
  for (const auto& g : init) points += size_t(g.nf) * g.np;
  const grid_shape g = elem == 4 ? make_shape<float>(sc.grid) : make_shape<double>(sc.grid);
  const double words = 8.0 * g.size() + 1.0 * sc.grid * sc.grid * (sc.grid + 2) + 40.0 * points;
  const double need = words * elem;
  const double have = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
  if (need > 0.8 * have) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "grid %d needs about %.1f GiB, more than 80%% of this machine's %.1f GiB",
                  sc.grid, need / (1 << 30), have / (1 << 30));
    throw input_error(buf);
  }
}

std::vector<group_init> scene_fibers(const scene& sc) {
  if (sc.kind == "torus") return build_torus(sc.torus, sc.grid);
  std::vector<group_init> init;
  for (const auto& f : sc.fibers)
    for (auto& g : read_fiber_file(f)) init.push_back(std::move(g));
  return init;
}

step_config scene_config(const scene& sc, bool simd) {
  step_config cfg;
  cfg.n = sc.grid, cfg.dt = sc.dt_or_default(), cfg.beta = sc.beta_or_default();
  cfg.rho = sc.rho, cfg.mu = sc.mu, cfg.kernel = sc.kernel;
  cfg.newton_tol = sc.newton_tol;  // 0: the solver's default for T
  cfg.newton_max_iter = sc.newton_max_iter;
  cfg.newton_fixed_point = sc.newton_fixed_point;
  cfg.simd = simd;
  return cfg;
}

namespace {

template <class T>
std::string state_checksum(ib_solver<T>& s) {
  checksum c;
  const grid_shape& g = s.shape();
  for (int comp = 0; comp < 3; ++comp)
    for (int k = 0; k < g.n; ++k)
      for (int j = 0; j < g.n; ++j) c.add(s.u[comp] + g.at(0, j, k), sizeof(T) * g.n);
  for (const auto& fg : s.fibers())
    for (const auto* a : {&fg.X.x, &fg.X.y, &fg.X.z})
      for (int k = 0; k < fg.X.np; ++k) c.add(a->data() + size_t(k) * fg.X.ld, sizeof(T) * fg.X.nf);
  return c.hex();
}

template <class T>
int run_typed(const scene& sc, const run_options& o, const fs::path& out,
              const std::vector<group_init>& init) {
  const step_config cfg = scene_config(sc, o.kernels == "simd");
  ib_solver<T> s(cfg, init);
  const int steps = o.steps >= 0 ? o.steps : sc.steps;

  std::ofstream csv(out / "diagnostics.csv");
  csv.precision(10);
  csv << "step,t,kinetic_energy,max_div,vol_outer,vol_inner,vol_between,newton_iters,cfl,bump\n";
  torus_probe<T> probe{sc, init, {}, {}, {}};
  std::vector<double> ts, bumps, times;
  diag_row first{}, last{};
  auto record = [&](int step, int its, bool full) {
    diag_row r{};
    r.step = step, r.t = step * cfg.dt, r.its = its;
    double umax;
    s.energy(r.ke, umax);
    r.cfl = umax * cfg.dt * sc.grid;
    r.div = full ? s.max_divergence() : NAN;
    probe.measure(s, r, full);
    if (full) write_row(csv, r);
    ts.push_back(r.t), bumps.push_back(r.bump);
    return r;
  };
  first = last = record(0, 0, true);
  nlohmann::json frames = {{"grid", sc.grid},
                           {"dt", cfg.dt},
                           {"centre_index", sc.grid / 2},
                           {"frames", nlohmann::json::array()}};
  const fs::path fdir = out / "frames";
  const auto frame_due = [&](int n) {
    return o.planes_every > 0 &&
           (n == 0 || (n >= o.planes_start && (n - o.planes_start) % o.planes_every == 0));
  };
  if (frame_due(0)) fs::create_directories(fdir), write_frame(fdir, 0, 0.0, s, frames);
  progress bar(steps, cfg.dt, o.quiet);
  std::string status = "ok", message;
  int done = 0, its_max = 0, failed = 0;
  for (int n = 1; n <= steps; ++n) {
    const auto t0 = std::chrono::steady_clock::now();
    const int its = s.step();
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    if (its < 0) {
      status = "unstable", failed = n;
      message = "Newton did not converge for the fiber forces at step " + std::to_string(n);
      break;
    }
    const diag_row row = record(n, its, n % o.diag_every == 0 || n == steps);
    if (!std::isfinite(row.ke) || !std::isfinite(row.cfl) || row.cfl > 1) {
      status = "unstable";
      message = (std::isfinite(row.ke) ? "CFL number " + std::to_string(row.cfl) + " > 1"
                                       : std::string("non-finite velocity")) +
                " at step " + std::to_string(n);
      if (n % o.diag_every != 0 && n != steps) write_row(csv, row);  // the failed step's row
      failed = n;
      break;
    }
    its_max = std::max(its_max, its), done = n;
    if (frame_due(n)) write_frame(fdir, n, n * cfg.dt, s, frames);
    if (!std::isnan(row.div)) last = row;  // the last full row: volume changes are taken to it
    bar.update(n);
  }
  bar.finish();
  csv.flush();
  if (o.planes_every > 0) std::ofstream(fdir / "index.json") << frames.dump(1) << "\n";

  nlohmann::json j;
  j["scene"] = sc.name, j["kind"] = sc.kind, j["grid"] = sc.grid, j["steps"] = steps;
  j["steps_completed"] = done, j["dt"] = cfg.dt, j["beta"] = cfg.beta, j["t_end"] = done * cfg.dt;
  j["rho"] = sc.rho, j["mu"] = sc.mu, j["kernel"] = kernel_name(sc.kernel);
  j["threads"] = omp_get_max_threads(), j["kernels"] = o.kernels;
  j["precision"] = sizeof(T) == 8 ? "double" : "float";
  int fibers = 0, points = 0;
  for (const auto& gi : init) fibers += gi.nf, points += gi.nf * gi.np;
  j["fibers"] = fibers, j["fiber_points"] = points;
  j["status"] = status;
  if (!message.empty()) j["message"] = message;
  if (failed) j["failed_step"] = failed;
  j["volume_change"] = nlohmann::json::object();
  if (sc.kind == "torus") {
    j["volume_change"] = {{"outer", rel_change(first.vout, last.vout)},
                          {"inner", rel_change(first.vin, last.vin)},
                          {"between", rel_change(first.vout - first.vin, last.vout - last.vin)}};
    j["volumes_initial"] = {
        {"outer", first.vout}, {"inner", first.vin}, {"between", first.vout - first.vin}};
    j["stiffness"] = sc.torus.stiffness, j["rest_length"] = sc.torus.rest_length;
  }
  double ke, umax;
  s.energy(ke, umax);
  j["max_divergence"] = umax > 0 ? s.max_divergence() * s.h() / umax : 0.0;
  j["kinetic_energy"] = ke;
  j["newton_iterations_max"] = its_max;
  const auto period = sc.kind == "torus" ? estimate_period(ts, bumps) : std::nullopt;
  j["period"] = period ? nlohmann::json(*period) : nlohmann::json(nullptr);
  j["state_checksum"] = state_checksum(s);
  j["seconds_per_step"] = {
      {"median", median(times)},
      {"min", times.empty() ? 0.0 : *std::min_element(times.begin(), times.end())}};
  j["peak_rss_mb"] = peak_rss_mb();
  nlohmann::json phases;
  for (int p = 0; p < ph_count; ++p) phases[phase_name(p)] = done ? s.phase_seconds[p] / done : 0.0;
  j["phase_seconds_per_step"] = phases;
  std::ofstream(out / "summary.json") << j.dump(2) << "\n";
  if (status != "ok") {
    std::cerr << "fiberflow: unstable: " << message << " (diagnostics so far in " << out.string()
              << ")\n";
    return exit_unstable;
  }
  return exit_ok;
}

}  // namespace

int run_command(const run_options& o) {
  fs::path out = o.out;
  try {
    if (o.precision != "double" && o.precision != "float")
      throw input_error("--precision must be double or float, got '" + o.precision + "'");
    if (o.kernels != "simd" && o.kernels != "ref")
      throw input_error("--kernels must be simd or ref, got '" + o.kernels + "'");
    if (o.diag_every < 1) throw input_error("--diag-every must be >= 1");
    if (o.planes_every < 0 || o.planes_start < 0)
      throw input_error("--planes and --planes-start must be >= 0");
    if (o.steps == 0 || o.steps < -1) throw input_error("--steps must be >= 1");
    if (o.threads < 0) throw input_error("--threads must be >= 1");
    scene sc = load_scene(o.scene, o.sets);
    if (out.empty()) out = fs::path("out") / sc.name;
    const std::vector<group_init> init = scene_fibers(sc);
    check_memory(sc, o.precision == "float" ? 4 : 8, init);
    if (o.threads > 0) omp_set_num_threads(o.threads);
    fs::create_directories(out);
    return o.precision == "float" ? run_typed<float>(sc, o, out, init)
                                  : run_typed<double>(sc, o, out, init);
  } catch (const input_error& e) {
    std::cerr << "fiberflow: error: " << e.what() << "\n";
    if (!out.empty()) {
      std::error_code ec;
      fs::create_directories(out, ec);
      std::ofstream(out / "error.txt") << e.what() << "\n";
    }
    return exit_bad_input;
  }
}

}  // namespace ff
