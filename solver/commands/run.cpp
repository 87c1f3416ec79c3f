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
#include "solver/dist/slabs.hpp"
#include "solver/output/checkpoint.hpp"
#include "solver/output/diagnostics.hpp"
#include "solver/output/frames.hpp"
#include "solver/output/summary.hpp"
#include "solver/output/vtk.hpp"
#include "solver/step/ib.hpp"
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

int run_command(const run_options& given) {
  run_options o = given;
  fs::path out = o.out;
  catch_interrupts();
  try {
    if (o.scene.empty() && o.restart.empty())
      throw input_error("a scene file (or --restart CHECKPOINT) is needed");
    resume_point rp;
    if (!o.restart.empty()) rp = open_restart(o);
    if (o.tolerance != 0)
      if (const int rc = apply_tolerance(o)) return rc;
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
    scene sc = load_scene(o.scene, o.sets);
    if (slabs* w = slabs::world()) w->set_lattice(sc.grid);  // enough planes for every rank?
    if (out.empty()) out = fs::path("out") / sc.name;
    // A restart's fibers are overwritten by the checkpoint: no relaxation for them.
    std::vector<group_init> init = scene_fibers(sc, o.restart.empty());
    if (o.threads > 0) omp_set_num_threads(o.threads);
    const std::size_t elem = o.precision == "float" ? 4 : 8;
    const store_options so = store_for(o, out, sc.grid, elem, omp_get_max_threads());
    check_memory(sc, elem, init, 1, !so.files);
    make_directory(out);
    const resume_point* from = o.restart.empty() ? nullptr : &rp;
    if (o.precision == "float") {
      runner<float> r(sc, o, out, init, so);
      return forget_points(init), r.run(from);
    }
    runner<double> r(sc, o, out, init, so);
    return forget_points(init), r.run(from);
  } catch (const input_error& e) {
    if (!io_root()) return exit_bad_input;  // every rank refuses; rank 0 says why
    std::cerr << "fiberflow: error: " << one_line(e.what()) << "\n";
    if (!out.empty()) {
      std::error_code ec;
      fs::create_directories(out, ec);
      std::ofstream(out / "error.txt") << one_line(e.what()) << "\n";
    }
    return exit_bad_input;
  } catch (const output_error& e) {
    if (io_root()) std::cerr << "fiberflow: error: " << one_line(e.what()) << "\n";
    slabs::abort(exit_output);  // rank 0 alone writes: the others must not wait for it
    return exit_output;
  } catch (const fs::filesystem_error& e) {  // not expected: each file's errors say more
    std::cerr << "fiberflow: error: " << one_line(e.what()) << "\n";
    return exit_output;
  } catch (const std::runtime_error& e) {  // a blow-up before the first step (the relaxation)
    std::cerr << "fiberflow: unstable: " << one_line(e.what()) << "\n";
    return exit_unstable;
  } catch (const std::exception& e) {  // not expected (out of memory...): still one line
    std::cerr << "fiberflow: error: internal error: " << one_line(e.what()) << "\n";
    return exit_unstable;
  }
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
  so.keep = o.keep_store;
  return so;
}

}  // namespace ff
