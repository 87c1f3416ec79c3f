// `fiberflow bench-step`: the full-step timing runs, with the phases and FFTW's 3D transform of
// the same lattice on the same threads as the yardstick.
#include "solver/bench_step.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "solver/ib.hpp"
#include "solver/run.hpp"
#include "solver/summary.hpp"

namespace ff {
namespace {

using clock_type = std::chrono::steady_clock;
double since(clock_type::time_point t0) {
  return std::chrono::duration<double>(clock_type::now() - t0).count();
}

// Median seconds of one in-place 3D r2c + c2r of n^3 (FFTW_MEASURE plans, `threads` threads).
template <class T>
double fft3d_seconds(int n, int threads, int reps) {
  using api = fftw_api<T>;
  const size_t size = size_t(n) * n * 2 * (n / 2 + 1);
  aligned_vector<T> a(size), a0(size);
  std::mt19937 rng(7);
  std::uniform_real_distribution<T> dist(-1, 1);
  for (auto& v : a0) v = dist(rng);
  typename api::plan fwd, inv;
  {
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    fwd = api::plan_3d(n, a.data(), true, threads, FFTW_MEASURE);
    inv = api::plan_3d(n, a.data(), false, threads, FFTW_MEASURE);
  }
  std::vector<double> ts;
  for (int r = 0; r < reps; ++r) {
    std::copy(a0.begin(), a0.end(), a.begin());  // c2r is unnormalized: start afresh each time
    const auto t0 = clock_type::now();
    api::execute(fwd);
    api::execute(inv);
    ts.push_back(since(t0));
  }
  std::lock_guard<std::mutex> lock(fftw_planner_mutex());
  api::destroy(fwd);
  api::destroy(inv);
  restore_shipped_wisdom<T>();  // the 3D planning's wisdom must not steer the next plane plans
  return median(ts);
}

scene bench_scene(const std::string& name, int grid) {
  const std::vector<std::string> sets = {"grid=" + std::to_string(grid)};
  if (std::filesystem::exists(name)) return load_scene(name, sets);
  if (name != "torus")
    throw input_error("--scene must be 'torus' or a scene file, got '" + name + "'");
  return builtin_torus(grid);
}

// Steps timed by default: about half a second at 2 threads, never fewer than 8.
int default_steps(int n) { return std::max(8, int(60.0 * std::pow(64.0 / n, 3))); }

template <class T>
nlohmann::json time_one(const scene& sc, const bench_options& o, int threads) {
  const std::vector<group_init> init = scene_fibers(sc);
  check_memory(sc, sizeof(T), init);
  omp_set_num_threads(threads);
  step_config cfg = scene_config(sc, true);
  cfg.threads = threads;
  ib_solver<T> s(cfg, init);
  for (int i = 0; i < o.warmup; ++i)
    if (s.step() < 0) throw std::runtime_error("Newton failed during the warm-up");
  s.phase_seconds = {};
  const int steps = o.steps > 0 ? o.steps : default_steps(sc.grid);
  std::vector<double> ts;
  for (int i = 0; i < steps; ++i) {
    const auto t0 = clock_type::now();
    if (s.step() < 0) throw std::runtime_error("Newton failed during the timing run");
    ts.push_back(since(t0));
  }
  nlohmann::json r;
  r["grid"] = sc.grid, r["threads"] = threads, r["precision"] = sizeof(T) == 8 ? "double" : "float";
  r["steps"] = steps, r["seconds_per_step"] = median(ts);
  r["seconds_per_step_min"] = *std::min_element(ts.begin(), ts.end());
  nlohmann::json ph;
  for (int p = 0; p < ph_count; ++p) ph[phase_name(p)] = s.phase_seconds[p] / steps;
  r["phases"] = ph;
  const double fft = fft3d_seconds<T>(sc.grid, threads, std::max(5, steps));
  r["fft3d_seconds"] = fft, r["step_over_fft3d"] = median(ts) / fft;
  int points = 0;
  for (const auto& g : init) points += g.nf * g.np;
  r["fiber_points"] = points;
  return r;
}

void print_row(const nlohmann::json& r) {
  std::printf("%5d %7d %9s %12.3f %12.3f %9.2f\n", r["grid"].get<int>(), r["threads"].get<int>(),
              r["precision"].get<std::string>().c_str(), 1e3 * r["seconds_per_step"].get<double>(),
              1e3 * r["fft3d_seconds"].get<double>(), r["step_over_fft3d"].get<double>());
  std::fflush(stdout);
}

}  // namespace

int bench_step_command(const bench_options& o) {
  fftw_api<double>::init_threads(), fftw_api<float>::init_threads();  // before any FFTW call
  return exit_status_of([&] {
    for (int n : o.grids)
      if (n < 8 || n % 2) throw input_error("--grid values must be even and >= 8");
    for (int t : o.threads)
      if (t < 1) throw input_error("--threads values must be >= 1");
    for (const auto& p : o.precision)
      if (p != "double" && p != "float")
        throw input_error("--precision must be double or float, got '" + p + "'");
    if (o.steps < 0 || o.warmup < 0) throw input_error("--steps and --warmup must be >= 0");
    nlohmann::json out;
    out["scene"] = o.scene, out["cores"] = std::thread::hardware_concurrency();
    out["warmup"] = o.warmup, out["results"] = nlohmann::json::array();
    std::printf(" grid threads precision  ms per step  fft3d ms  step/fft3d\n");
    for (const auto& p : o.precision)
      for (int n : o.grids) {
        const scene sc = bench_scene(o.scene, n);
        for (int t : o.threads) {
          out["results"].push_back(p == "float" ? time_one<float>(sc, o, t)
                                                : time_one<double>(sc, o, t));
          print_row(out["results"].back());
        }
      }
    if (!o.out.empty()) {
      std::ofstream f(o.out);
      if (!f) throw input_error("cannot write '" + o.out + "'");
      f << out.dump(2) << "\n";
    }
    return int(exit_ok);
  });
}

}  // namespace ff
