// The run command: set up the scene, step it, watch for blow-up, write what was measured.
#include "solver/commands/run.hpp"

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
#include "solver/commands/runner.hpp"
#include "solver/commands/tradeoff.hpp"
#include "solver/commands/trial.hpp"
#include "solver/output/checkpoint.hpp"
#include "solver/output/diagnostics.hpp"
#include "solver/output/frames.hpp"
#include "solver/output/summary.hpp"
#include "solver/output/vtk.hpp"
#include "solver/ranks/ib_solver.hpp"
#include "solver/ranks/slabs.hpp"
#include "solver/store/central_memory.hpp"

namespace ff {

namespace {
// The fibers' points and tethers, once the solver holds them: the run keeps their shapes (the
// diagnostics' meshes) and no copy of what every rank's solver has.
void forget_points(std::vector<group_init>& init) {
  for (group_init& gi : init)
    for (auto* v : {&gi.x, &gi.y, &gi.z, &gi.kappa, &gi.amp, &gi.offset, &gi.period})
      std::vector<double>().swap(*v);
}
}  // namespace
namespace fs = std::filesystem;

using run_detail::make_directory;
using run_detail::runner;

namespace {
// A restart must have steps left to run.
void check_resume(const resume_point& rp, const run_options& o, const scene& sc) {
  const int n0 = checkpoint_step(rp.header);
  const long end = o.steps >= 0 ? long(n0) + o.steps : sc.steps;
  if (end <= n0)
    throw input_error("the checkpoint is at step " + std::to_string(n0) + ", the scene stops at " +
                      std::to_string(sc.steps) + ": give --steps N to run N more");
}
}  // namespace

int run_command(const run_options& given) {
  run_options o = given;
  fs::path out = o.out;
  catch_interrupts();
  slabs* w = slabs::world();
  scene sc;
  resume_point rp;
  store_options so;
  std::vector<group_init> layout;  // the fibers as built (their shapes; relaxed later)
  // The set-up: what every rank reads alike (the options, the scene and its fibers' files, a
  // checkpoint's header, the memory a rank's part needs); an error on any rank is every rank's,
  // said once (errors.hpp), and the run's error.txt says it too.
  std::string said;
  const int rc = on_every_rank(
      [&] {
        if (o.scene.empty() && o.restart.empty())
          throw input_error("a scene file (or --restart CHECKPOINT) is needed");
        if (!o.restart.empty()) rp = open_restart(o);
        if (o.tolerance != 0)
          if (const int r = apply_tolerance(o)) return r;
        check_options(o);
        sc = run_scene(o);
        if (w) w->set_lattice(sc.grid);  // enough planes for every rank?
        if (out.empty())  // a restart's beside its checkpoint: a directory of its own there
          out = o.restart.empty() ? fs::path("out") / sc.name
                                  : fs::path(o.restart).parent_path() /
                                        ("restart_" + std::to_string(checkpoint_step(rp.header)));
        if (!o.restart.empty()) check_resume(rp, o, sc);
        layout = build_fibers(sc);
        if (o.threads > 0) omp_set_num_threads(o.threads);
        const std::size_t elem = o.precision == "float" ? 4 : 8;
        so = store_for(o, out, sc.grid, elem, omp_get_max_threads());
        const bool streamed = streamed_schedule(o.schedule) || so.files;
        scene_config(sc, o.kernels == "simd", streamed);  // (its refusals)
        if (w && w->size() > 1 && streamed)
          throw input_error(
              "the streamed schedule (and --central-memory) runs in one process: "
              "run it without mpirun, or drop --schedule streamed");
        check_memory(sc, elem, layout, 1, !so.files, w);
        if (io_root()) make_directory(out);
        return 0;
      },
      &said);
  if (rc) {
    if (rc == exit_bad_input && io_root() && !out.empty() && !said.empty()) {
      std::error_code ec;
      fs::create_directories(out, ec);
      std::ofstream(out / "error.txt") << said.substr(said.find(':') + 2) << "\n";
    }
    return rc;
  }
  // The run: an error one rank meets alone ends the job with its status (errors.hpp).
  return on_this_rank([&] {
    // A restart's fibers are overwritten by the checkpoint: no relaxation for them.
    std::vector<group_init> init =
        o.restart.empty() && relaxes(sc) ? scene_fibers(sc, true, w) : std::move(layout);
    const resume_point* from = o.restart.empty() ? nullptr : &rp;
    if (o.precision == "float") {
      runner<float> r(sc, o, out, init, so);
      return forget_points(init), r.run(from);
    }
    runner<double> r(sc, o, out, init, so);
    return forget_points(init), r.run(from);
  });
}

void check_options(const run_options& o) {
  if (o.precision != "double" && o.precision != "float")
    throw input_error("--precision must be double or float, got '" + o.precision + "'");
  if (o.kernels != "simd" && o.kernels != "ref")
    throw input_error("--kernels must be simd or ref, got '" + o.kernels + "'");
  if (o.diag_every < 1) throw input_error("--diag-every must be >= 1");
  if (o.planes_every < 0 || o.planes_start < 0 || o.frames_every < 0 || o.checkpoint_every < 0)
    throw input_error("--planes, --planes-start, --frames and --checkpoint-every must be >= 0");
  if (o.steps == 0 || o.steps < -1) throw input_error("--steps must be >= 1");
  if (o.steps > 1000000000) throw input_error("--steps must be <= 1000000000");
  if (o.threads < 0) throw input_error("--threads must be >= 1");
}

bool streamed_schedule(const std::string& schedule) {
  if (!schedule.empty() && schedule != "phases" && schedule != "streamed")
    throw input_error("--schedule must be phases or streamed, got '" + schedule + "'");
  return schedule == "streamed";
}

store_options store_for(const run_options& o, const fs::path& out, int grid, std::size_t elem,
                        int threads) {
  streamed_schedule(o.schedule);
  store_options so;
  if (o.central_memory.empty()) {
    if (!o.store.empty() || o.keep_store)
      throw input_error("--store and --keep-store go with --central-memory SIZE");
    return so;
  }
  if (o.schedule == "phases")
    throw input_error("--central-memory runs the streamed schedule, not --schedule phases");
  so.files = true;
  so.ring = ring_for(grid, elem, threads, parse_size(o.central_memory));
  so.dir = o.store.empty() ? out : fs::path(o.store);
  if (!o.store.empty()) {  // its own directory is made, not a chain of parents
    const fs::path parent = fs::absolute(so.dir).parent_path();
    std::error_code ec;
    if (!fs::exists(so.dir, ec) && !fs::exists(parent, ec))
      throw input_error("--store '" + o.store + "': its parent directory '" + parent.string() +
                        "' does not exist (the store's own directory is made, not its parents)");
  }
  so.keep = o.keep_store;
  return so;
}

}  // namespace ff
