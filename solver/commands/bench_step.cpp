// `fiberflow bench-step`: the full-step timing runs, with the phases and FFTW's 3D transform of
// the same lattice on the same threads as the yardstick.
#include "solver/commands/bench_step.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "solver/commands/run.hpp"
#include "solver/output/atomic_file.hpp"
#include "solver/output/diagnostics.hpp"
#include "solver/output/summary.hpp"
#include "solver/ranks/ib_solver.hpp"
#include "solver/ranks/slabs.hpp"
#include "solver/step/markers.hpp"

namespace ff {
namespace {

using clock_type = std::chrono::steady_clock;
double since(clock_type::time_point t0) {
  return std::chrono::duration<double>(clock_type::now() - t0).count();
}

// One in-place 3D r2c + c2r of n^3 on `threads` threads (FFTW_MEASURE plans), timed on demand:
// the yardstick of this machine's speed.
template <class T>
class fft3d_yardstick {
  using api = fftw_api<T>;
  aligned_vector<T> a_, a0_;
  typename api::plan fwd_, inv_;

 public:
  fft3d_yardstick(int n, int threads) : a_(size_t(n) * n * 2 * (n / 2 + 1)), a0_(a_.size()) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<T> dist(-1, 1);
    for (auto& v : a0_) v = dist(rng);
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    fwd_ = api::plan_3d(n, a_.data(), true, threads, FFTW_MEASURE);
    inv_ = api::plan_3d(n, a_.data(), false, threads, FFTW_MEASURE);
    restore_shipped_wisdom<T>();  // the 3D planning's wisdom must not steer later plane plans
  }
  fft3d_yardstick(const fft3d_yardstick&) = delete;
  fft3d_yardstick& operator=(const fft3d_yardstick&) = delete;
  ~fft3d_yardstick() {
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    api::destroy(fwd_);
    api::destroy(inv_);
  }
  double seconds() {
    std::copy(a0_.begin(), a0_.end(), a_.begin());  // c2r is unnormalized: start afresh
    const auto t0 = clock_type::now();
    api::execute(fwd_);
    api::execute(inv_);
    return since(t0);
  }
};

scene bench_scene(const std::string& name, int grid) {
  const std::vector<std::string> sets = {"grid=" + std::to_string(grid)};
  if (std::filesystem::exists(name)) return load_scene(name, sets);
  if (name != "torus")
    throw input_error("--scene must be 'torus' or a scene file, got '" + name + "'");
  return builtin_torus(grid);
}

// After step `step` of the warm-up or the timing run (its: its status): a blow-up as run reports
// it, the reason and the step (Newton or Krylov failed, a non-finite velocity, CFL number > 1).
template <class T>
void check_stable(ib_solver<T>& s, int its, const scene& sc, int step, const char* when) {
  diag_row r{};
  if (its >= 0) {
    double umax;
    s.energy(r.ke, umax);
    r.cfl = umax * sc.dt_or_default() * sc.grid;
  }
  const std::string why = blow_up_reason(its, r);  // (every rank the same: reduced values)
  if (!why.empty())
    throw agreed_error(exit_unstable,
                       "unstable: the scene blows up at grid " + std::to_string(sc.grid) + ": " +
                           why + " at step " + std::to_string(step) + " (" + when +
                           "); a smaller dt may hold it (--set dt=... in a scene file)",
                       io_root());
}

// Steps timed by default: about half a second at 2 threads, never fewer than 8.
int default_steps(int n) { return std::max(8, int(60.0 * std::pow(64.0 / n, 3))); }

// A solver per (thread count, schedule) and an FFT yardstick per thread count, timed in turns:
// `rounds` rounds, each a run of about steps / rounds steps, then as many 3D transforms, on every
// solver in turn. The machine's speed drifts by tens of percent from one second to the next;
// taking turns puts the drift into every solver and into the yardstick alike, so their ratios
// are measured in one run.
template <class T>
struct timed_turns {
  std::vector<std::unique_ptr<ib_solver<T>>> solver;
  std::vector<std::function<double()>> fft;  // one 3D r2c + c2r, timed
  std::vector<std::vector<double>> step_s, fft_s;
  // bytes, messages this rank sent and seconds in the exchanges, per step, by kind
  std::vector<std::array<double, ex_kinds>> sent, msgs, wait;
  std::vector<std::array<std::vector<double>, ph_count>> phase_s;  // per step, as step_s
  std::vector<op_counts> ops;  // the operations of the timed steps, each solver's

  std::vector<int> yardstick;  // each solver's FFT yardstick
  void run(const scene& sc, int first, int steps, int ffts, int rounds) {
    step_s.assign(solver.size(), {}), fft_s.assign(fft.size(), {});
    phase_s.assign(solver.size(), {}), sent.assign(solver.size(), {}), msgs = wait = sent;
    ops.assign(solver.size(), {});
    for (int r = 0; r < rounds; ++r)
      for (size_t i = 0; i < solver.size(); ++i) {
        omp_set_num_threads(solver[i]->threads());
        slabs* w = solver[i]->mpi();
        const std::array<double, ex_kinds> b0 = w ? w->bytes : std::array<double, ex_kinds>{},
                                           s0 = w ? w->seconds : b0, m0 = w ? w->messages : b0;
        const op_counts o0 = solver[i]->operations();
        for (int k = share(steps, r, rounds).first; k < share(steps, r, rounds).second; ++k) {
          const std::array<double, ph_count> before = solver[i]->phase_seconds;
          const auto t0 = clock_type::now();
          const int its = solver[i]->step();
          step_s[i].push_back(since(t0));
          check_stable(*solver[i], its, sc, first + k + 1, "timing run");
          for (int p = 0; p < ph_count; ++p)
            phase_s[i][p].push_back(solver[i]->phase_seconds[p] - before[p]);
        }
        const op_counts o1 = solver[i]->operations();
        ops[i].vector_potential += o1.vector_potential - o0.vector_potential;
        ops[i].poisson_solves += o1.poisson_solves - o0.poisson_solves;
        ops[i].spreadings += o1.spreadings - o0.spreadings;
        ops[i].interpolations += o1.interpolations - o0.interpolations;
        for (int c = 0; w && c < ex_kinds; ++c)
          sent[i][c] += (w->bytes[c] - b0[c]) / steps,
              wait[i][c] += (w->seconds[c] - s0[c]) / steps,
              msgs[i][c] += (w->messages[c] - m0[c]) / steps;
        const int y = yardstick[i];
        if (i + 1 < solver.size() && yardstick[i + 1] == y) continue;  // after its last solver
        for (int k = share(ffts, r, rounds).first; k < share(ffts, r, rounds).second; ++k)
          fft_s[y].push_back(fft[y]());
      }
  }
};

// One entry per thread count of o, all timed on one grid in turns.
template <class T>
std::vector<nlohmann::json> time_grid(const scene& sc, const bench_options& o) {
  slabs* w = slabs::world();
  const bool ranks = w && w->size() > 1;
  if (ranks) w->set_lattice(sc.grid);
  const std::vector<group_init> init = scene_fibers(sc, true, ranks ? w : nullptr);
  all_or_none([&] {
    check_memory(sc, sizeof(T), init, int(o.threads.size() * o.schedule.size()), true,
                 ranks ? w : nullptr);
  });
  timed_turns<T> tt;
  struct kind {
    int threads;
    std::string schedule, zlines;
  };
  std::vector<kind> what;  // each solver's threads, schedule and z-lines
  for (size_t ti = 0; ti < o.threads.size(); ++ti)
    for (const auto& sched : o.schedule)
      for (const auto& zl : o.zlines) {
        if (!ranks && zl != o.zlines[0]) continue;  // one process: no z-lines across ranks
        const int threads = o.threads[ti];
        omp_set_num_threads(threads);
        step_config cfg = scene_config(sc, true, streamed_schedule(sched));
        cfg.threads = threads;
        auto& s = *tt.solver.emplace_back(
            std::make_unique<ib_solver<T>>(cfg, init, store_options{}, ranks ? w : nullptr));
        s.want(true, false, false);  // the energy (its max: the CFL check), nothing kept
        for (int i = 0; i < o.warmup; ++i) check_stable(s, s.step(), sc, i + 1, "warm-up");
        s.phase_seconds = {};
        tt.yardstick.push_back(int(ti)), what.push_back({threads, sched, zl});
      }
  const int nranks = tt.solver[0]->ranks();
  for (int threads : o.threads) {
    if (nranks > 1) {  // FFTW-MPI's own transform on the same ranks
      auto y = std::make_shared<mpi_fft3d<T>>(sc.grid, threads);
      tt.fft.push_back([y] { return y->seconds(); });
    } else {
      auto y = std::make_shared<fft3d_yardstick<T>>(sc.grid, threads);
      tt.fft.push_back([y] { return y->seconds(); });
    }
  }
  const int steps = o.steps > 0 ? o.steps : default_steps(sc.grid);
  tt.run(sc, o.warmup, steps, std::max(6, steps), std::min(steps, 6));
  std::vector<nlohmann::json> out;
  for (size_t i = 0; i < tt.solver.size(); ++i) {
    const std::vector<double>& ts = tt.step_s[i];
    nlohmann::json r, ph;
    r["grid"] = sc.grid, r["threads"] = what[i].threads, r["schedule"] = what[i].schedule;
    r["precision"] = sizeof(T) == 8 ? "double" : "float";
    r["interaction"] = interaction_name(sc.interaction);
    r["coupling"] = coupling_name(sc.coupling);
    r["steps"] = steps, r["seconds_per_step"] = median(ts);
    r["seconds_per_step_min"] = *std::min_element(ts.begin(), ts.end());
    const bool streamed = tt.solver[i]->streamed();
    slabs* w = tt.solver[i]->mpi();
    const auto largest = [&](double v) {  // under MPI: the largest rank's (a collective call)
      if (!w) return v;
      const std::vector<double> all = w->all_values(v);
      return *std::max_element(all.begin(), all.end());
    };
    for (int p = 0; p < ph_count; ++p)
      if (schedule_phase(streamed, p, sc.interaction == interaction_kind::divfree))
        ph[phase_name(p)] = largest(median(tt.phase_s[i][p]));
    if (sc.coupling == coupling_kind::implicit)
      ph[phase_name(ph_krylov)] = median(tt.phase_s[i][ph_krylov]);
    if (nranks > 1) {  // the exchanges: their time, and the bytes this rank sent per step
      ph[phase_name(ph_comm)] = largest(median(tt.phase_s[i][ph_comm]));
      nlohmann::json b, sec, m;
      for (int c = 0; c < ex_kinds; ++c)
        b[exchange_name(c)] = tt.sent[i][c], sec[exchange_name(c)] = tt.wait[i][c],
        m[exchange_name(c)] = tt.msgs[i][c];
      r["bytes_sent_per_step"] = b, r["communication_seconds_per_step"] = sec,
      r["messages_sent_per_step"] = m;
    }
    r["phases"] = ph, r["ranks"] = nranks;
    r["operations_per_step"] = operations_per_step(tt.ops[i], op_counts{}, steps);
    if (nranks > 1) r["zlines"] = what[i].zlines;
    const double fft = median(tt.fft_s[tt.yardstick[i]]);
    r["fft3d_seconds"] = fft, r["step_over_fft3d"] = median(ts) / fft;
    r["fiber_points"] = tt.solver[i]->points();
    out.push_back(r);
  }
  return out;
}

void print_row(const nlohmann::json& r, bool& header) {
  if (!header)  // once, before the first row (none if the first grid fails)
    std::printf(" grid ranks threads precision schedule  ms per step  fft3d ms  step/fft3d\n");
  header = true;
  std::printf("%5d %5d %7d %9s %8s %12.3f %12.3f %9.2f\n", r["grid"].get<int>(),
              r["ranks"].get<int>(), r["threads"].get<int>(),
              r["precision"].get<std::string>().c_str(), r["schedule"].get<std::string>().c_str(),
              1e3 * r["seconds_per_step"].get<double>(), 1e3 * r["fft3d_seconds"].get<double>(),
              r["step_over_fft3d"].get<double>());
  std::fflush(stdout);
}

}  // namespace

int bench_step_command(const bench_options& o) {
  fftw_api<double>::init_threads(), fftw_api<float>::init_threads();  // before any FFTW call
  // The options and scenes, alike on every rank: an error is every rank's, said once.
  const int rc = on_every_rank([&] {
    for (int n : o.grids)
      if (n < 8 || n % 2) throw input_error("--grid values must be even and >= 8");
    for (int t : o.threads)
      if (t < 1) throw input_error("--threads values must be >= 1");
    for (const auto& p : o.precision)
      if (p != "double" && p != "float")
        throw input_error("--precision must be double or float, got '" + p + "'");
    for (const auto& s : o.schedule) streamed_schedule(s);
    for (const auto& z : o.zlines)
      if (z == "transpose")
        throw input_error(
            "--zlines transpose is gone: each rank holds only its slab, and the z-lines cross "
            "the ranks by the pipeline (--zlines pipeline)");
      else if (z != "pipeline")
        throw input_error("--zlines must be pipeline, got '" + z + "'");
    if (o.steps < 0 || o.warmup < 0) throw input_error("--steps and --warmup must be >= 0");
    slabs* w = slabs::world();
    for (int n : o.grids) {
      const scene sc = bench_scene(o.scene, n);
      if (w && w->size() > 1) w->set_lattice(n);  // enough planes for every rank?
      for (const auto& sched : o.schedule) {
        scene_config(sc, true, streamed_schedule(sched));  // (its refusals)
        if (w && w->size() > 1 && streamed_schedule(sched))
          throw input_error(
              "the streamed schedule runs in one process: run it without mpirun, or drop "
              "--schedule streamed");
      }
    }
    return 0;
  });
  if (rc) return rc;
  return on_this_rank([&] {
    nlohmann::json out;
    out["scene"] = o.scene, out["cores"] = std::thread::hardware_concurrency();
    out["warmup"] = o.warmup, out["results"] = nlohmann::json::array();
    const slabs* w = slabs::world();
    out["ranks"] = w ? w->size() : 1;
    bool header = false;
    for (const auto& p : o.precision)
      for (int n : o.grids) {
        const scene sc = bench_scene(o.scene, n);
        for (const auto& r : p == "float" ? time_grid<float>(sc, o) : time_grid<double>(sc, o)) {
          out["results"].push_back(r);
          if (io_root()) print_row(r, header);
        }
      }
    if (!o.out.empty() && io_root()) {
      std::ofstream f(o.out);
      if (!f) throw output_error(write_failure(errno, o.out));
      f << out.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    }
    return int(exit_ok);
  });
}

}  // namespace ff
