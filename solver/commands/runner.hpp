// The run command's loop (private to solver/commands/run.cpp): one run, its steps, blow-up
// detection, interrupts, and everything it writes, in pieces.
#pragma once
#include <omp.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numeric>

#include "solver/commands/interrupt.hpp"
#include "solver/commands/progress.hpp"
#include "solver/commands/run.hpp"
#include "solver/output/beats.hpp"
#include "solver/output/checkpoint.hpp"
#include "solver/output/checkpoint_read.hpp"
#include "solver/output/diagnostics.hpp"
#include "solver/output/frames.hpp"
#include "solver/output/summary.hpp"
#include "solver/output/vtk.hpp"
#include "solver/ranks/ib_solver.hpp"

namespace ff {
namespace run_detail {
namespace fs = std::filesystem;

inline double max_of(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

inline void make_directory(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw output_error("cannot create the output directory '" + dir.string() +
                       "': " + (ec ? ec.message() : std::string("not a directory")));
}

template <class T>
struct runner;
// What a run is and how it went, without a measurement (no collective call); and the summary:
// that and what was measured (a collective call under MPI). solver/commands/run_summary.hpp.
template <class T>
nlohmann::json run_head(const runner<T>& r, const resume_point* rp);
template <class T>
nlohmann::json run_summary(runner<T>& r, const resume_point* rp);

// One run: the loop of steps and everything it writes, in pieces.
template <class T>
struct runner {
  using state = typename ib_solver<T>::state;
  const scene& sc;
  const run_options& o;
  const fs::path out;
  const std::vector<group_init>& init;
  const step_config cfg;
  ib_solver<T> s;
  std::ofstream csv;
  torus_probe<T> probe;
  std::vector<double> ts, bumps, times;
  beat_series beats;  // the chamber's rows (a [chamber]: summary.json's "beats")
  diag_row first{}, last{};
  nlohmann::json frames, vtk;  // the frames' indexes
  state good;                  // the state before the step under way: the last good state
  int n0 = 0, steps = 0, done = 0, its_max = 0, failed = 0;
  long krylov_sum = 0, krylov_runs = 0;  // the implicit coupling's iterations over the steps run
  int krylov_max = 0;
  std::string status = "ok", message;
  std::vector<std::string> checkpoints;
  std::string fingerprint;               // of the scene file, for the checkpoints (read once)
  std::uint64_t io0[2] = {0, 0};         // the store's bytes read and written before the first step
  double wait0 = 0;                      // and its waits
  op_counts ops0;                        // the operations before the first step
  std::array<double, ex_kinds> sent0{};  // and the bytes this rank had sent

  runner(const scene& sc_, const run_options& o_, const fs::path& out_,
         const std::vector<group_init>& init_, const store_options& so)
      : sc(sc_),
        o(o_),
        out(out_),
        init(init_),
        cfg(scene_config(sc_, o_.kernels == "simd", streamed_schedule(o_.schedule) || so.files)),
        s(cfg, init_, so, slabs::world()),
        probe{sc_, init_, {}} {
    fingerprint = file_fingerprint(o.scene);
    note_heap();  // the solver made
    frames = {{"grid", sc.grid},
              {"dt", cfg.dt},
              {"centre_index", sc.grid / 2},
              {"frames", nlohmann::json::array()}};
  }

  // Every rank runs the same loop (the same collective calls); rank 0 alone writes.
  static bool root() { return io_root(); }

  // Opened once the input is known good: a refused restart leaves only error.txt.
  void open_csv() {
    if (!root()) return;
    csv.open(out / "diagnostics.csv");
    if (!csv) throw output_error(write_failure(errno, out / "diagnostics.csv"));
    csv.precision(10);
    csv << diag_header(sc);
  }

  void row_out(const diag_row& r) {
    if (!root()) return;
    write_row(csv, r, sc);
    if (!csv) throw output_error(write_failure(errno, out / "diagnostics.csv"));
  }

  diag_row record(int step, int its, bool full) {
    const diag_row r = measure_row(s, probe, cfg, step, its, full);
    if (full) row_out(r);
    ts.push_back(r.t), bumps.push_back(r.bump);
    if (full && sc.chamber >= 0)
      beats.add(r.t, r.chamber_volume, r.chamber_pressure, r.outflow, r.backflow);
    return r;
  }

  // The state and step of a checkpoint; volume changes stay relative to the first run's start.
  void resume(const resume_point& rp) {
    read_state<T>(*rp.src, rp.header, rp.payload_at, s);
    n0 = done = checkpoint_step(rp.header);
    note_heap();
  }

  nlohmann::json header(int step) const {
    return checkpoint_header(sc, cfg, {o.scene, fingerprint, o.sets, o.kernels}, step, first.vout,
                             first.vin);
  }
  // DIR/checkpoint_<step>.ck, atomically; the last two are kept.
  std::string checkpoint(int step) {
    char name[40];
    std::snprintf(name, sizeof name, "checkpoint_%d.ck", step);
    checkpoints.push_back((out / name).string());
    if (s.mpi())  // every rank writes its planes
      write_checkpoint_ranks<T>(out / name, header(step), s);
    else
      write_checkpoint<T>(out / name, header(step), s);
    note_heap();
    if (!root()) return checkpoints.back();
    std::vector<fs::path> all;
    std::error_code ec;
    for (fs::directory_iterator e(out, ec), end; !ec && e != end; e.increment(ec))
      if (e->path().extension() == ".ck" &&
          e->path().filename().string().rfind("checkpoint_", 0) == 0)
        all.push_back(e->path());
    const auto step_of = [](const fs::path& p) { return std::atoll(p.stem().c_str() + 11); };
    std::sort(all.begin(), all.end(),
              [&](const fs::path& a, const fs::path& b) { return step_of(a) < step_of(b); });
    for (size_t i = 0; i + 2 < all.size(); ++i) fs::remove(all[i], ec);
    return (out / name).string();
  }

  // A signal seen by any rank stops every rank after the same step.
  bool interrupted() {
    const bool mine = interrupt_signal() != 0;
    slabs* w = s.mpi();
    return w ? w->any(mine) : mine;
  }

  bool planes_due(int n) const {
    return o.planes_every > 0 &&
           (n == 0 || (n >= o.planes_start && (n - o.planes_start) % o.planes_every == 0));
  }
  bool vtk_due(int n) const { return o.frames_every > 0 && n % o.frames_every == 0; }
  bool frame_due(int n) const { return planes_due(n) || vtk_due(n); }
  void frame(int n) {
    const fs::path fdir = out / "frames";
    const bool planes = planes_due(n), vtk_due = this->vtk_due(n);
    if (!planes && !vtk_due) return;
    const bool pieces = vtk_due && s.mpi();  // under MPI each rank writes its piece
    if (pieces) {
      if (root()) make_directory(fdir);
      s.mpi()->any(false);  // the directory is there for every rank
      write_vtk_pieces(fdir, n, n * cfg.dt, s, vtk);
    }
    if (!planes && pieces) return;
    if (root()) make_directory(fdir);
    if (s.mpi()) s.mpi()->any(false);                         // the directory is there
    if (planes) write_frame(fdir, n, n * cfg.dt, s, frames);  // (collective)
    if (vtk_due && !pieces) write_vtk_frame(fdir, n, n * cfg.dt, s, vtk);
    note_heap();
  }

  // Step n; false (status, message, failed set) when it blew up.
  bool advance(int n, int last_step) {
    s.save_state(good, false);  // the streamed step keeps u^n itself until the next step
    const bool full = n % o.diag_every == 0 || n == last_step;
    s.want(true, full, frame_due(n));
    const auto t0 = std::chrono::steady_clock::now();
    const int its = s.step();
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    if (its < 0) {
      message = blow_up_reason(its, {}) + " at step " + std::to_string(n) + blow_up_hint(its);
      return false;
    }
    const diag_row row = record(n, its, full);
    if (const std::string why = blow_up_reason(its, row); !why.empty()) {
      message = why + " at step " + std::to_string(n) + blow_up_hint(its);
      if (n % o.diag_every != 0 && n != last_step) row_out(row);  // the failed step's row
      return false;
    }
    its_max = std::max(its_max, its), done = n;
    krylov_sum += s.krylov_iterations(), ++krylov_runs;
    krylov_max = std::max(krylov_max, s.krylov_iterations());
    if (!std::isnan(row.div)) last = row;  // the last full row: volume changes are taken to it
    return true;
  }

  int run(const resume_point* rp) {
    if (rp) resume(*rp);
    const int end = o.steps >= 0 ? n0 + o.steps : sc.steps;  // (> n0: run.cpp checked)
    open_csv();
    std::error_code ec;  // an earlier run's verdict would sit beside this run's files until the end
    fs::remove(out / "summary.json", ec), fs::remove(out / "error.txt", ec);
    if (root() && o.frames_every == 0) fs::remove(out / "frames" / "frames.pvd", ec);
    if (root() && o.planes_every == 0) fs::remove(out / "frames" / "index.json", ec);
    first = last = record(n0, 0, true);
    if (rp)
      first.vout = initial_volume(rp->header, "outer"),
      first.vin = initial_volume(rp->header, "inner");
    else
      frame(0);
    steps = end;
    if (s.store())
      io0[0] = s.store()->bytes_read(), io0[1] = s.store()->bytes_written(),
      wait0 = s.store()->wait_seconds();
    ops0 = s.operations();
    if (s.mpi()) sent0 = s.mpi()->bytes;
    progress bar(end - n0, cfg.dt, o.quiet || !root(), n0);
    try {
      loop(end, bar);
      bar.finish();
      finish(rp);
    } catch (const output_error&) {
      bar.finish();
      status = "output failed";
      try {  // what can still be said, if the disk lets it (under MPI: no collective call, the
             // other ranks are elsewhere; the measurements need them)
        if (root())
          write_atomically(out / "summary.json",
                           (s.mpi() ? run_head(*this, rp) : run_summary(*this, rp))
                                   .dump(2, ' ', false, nlohmann::json::error_handler_t::replace) +
                               "\n");
      } catch (const output_error&) {
      }
      throw;
    }
    if (status == "ok") return exit_ok;
    if (!root()) return status == "interrupted" ? 128 + interrupt_signal() : exit_unstable;
    if (status == "interrupted") {
      const int sig = interrupt_signal();
      // the restart runs to the scene's steps unless told: the rest of this run's, if other
      const std::string more = steps != sc.steps ? " --steps " + std::to_string(steps - done) : "";
      std::cerr << one_line("fiberflow: interrupted by " + std::string(signal_name(sig)) +
                            " after step " + std::to_string(done) + "; checkpoint " +
                            checkpoints.back() + " (go on: fiberflow run --restart " +
                            checkpoints.back() + more + ")")
                << "\n";
      return 128 + sig;
    }
    std::cerr << one_line("fiberflow: unstable: " + message + " (diagnostics so far in " +
                          out.string() + ")")
              << "\n";
    return exit_unstable;
  }

  // Steps n0+1..end, each with its frames and checkpoint; stops at a blow-up (the last good
  // state checkpointed) or an interrupt (the step finished, then checkpointed).
  void loop(int end, progress& bar) {
    for (int n = n0 + 1; n <= end; ++n) {
      if (!advance(n, end)) {
        status = "unstable", failed = n;
        s.restore_state(good);
        message +=
            "; the last good state (step " + std::to_string(n - 1) + ") is in " + checkpoint(n - 1);
        return;
      }
      frame(n);
      const bool due = o.checkpoint_every > 0 && n % o.checkpoint_every == 0;
      if (due) checkpoint(n);
      bar.update(n - n0);
      if (interrupted() && n < end) {
        status = "interrupted";
        message = std::string("interrupted by ") + signal_name(interrupt_signal()) +
                  " after step " + std::to_string(n);
        if (!due) checkpoint(n);
        return;
      }
    }
  }

  // The files written once at the end: diagnostics, frame indexes, velocity, summary.
  void finish(const resume_point* rp) {
    const nlohmann::json sum = run_summary(*this, rp);  // collective under MPI
    if (o.save_velocity) s.with_planes([&] { write_velocity(out / "velocity.npy", s); });
    if (!root()) return;
    csv.flush();
    if (!csv) throw output_error(write_failure(errno, out / "diagnostics.csv"));
    if (o.planes_every > 0)
      write_atomically(out / "frames" / "index.json",
                       frames.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
    if (o.frames_every > 0) finish_pvd(out / "frames", vtk);
    write_atomically(out / "summary.json",
                     sum.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
  }
};

}  // namespace run_detail
}  // namespace ff

#include "solver/commands/run_summary.hpp"
