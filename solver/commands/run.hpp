// `fiberflow run`: a scene from its file to diagnostics.csv and summary.json.
#pragma once
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "solver/ranks/errors.hpp"
#include "solver/ranks/slabs.hpp"
#include "solver/scene/scene.hpp"
#include "solver/scene/setup.hpp"
#include "solver/step/phases.hpp"
#include "solver/store/plane_store.hpp"

namespace ff {

struct run_options {
  std::string scene;       // scene file
  std::string scene_text;  // a restart's: the checkpoint's copy of the scene (else read)
  std::vector<std::string> fiber_texts;  // and of its fiber files
  std::vector<std::string> sets;         // --set key=value overrides
  std::string out;                       // output directory; default out/<scene name>
  int threads = 0;                       // 0: OpenMP's default
  int steps = -1;                        // overrides the scene's steps when >= 0
  std::string precision = "double";
  std::string kernels = "simd";  // "simd" or "ref": the implementation of every kernel
  bool precision_given = false;  // --precision or --kernels on the command line (a restart
  bool kernels_given = false;    // refuses them: the checkpoint's are used)
  int diag_every = 1;            // a diagnostics row every k steps (and the last)
  bool quiet = false;            // no progress line
  int planes_every = 0;          // frames (solver/output/frames.hpp) every K steps; 0: none
  int planes_start = 0;          // the first frame's step (step 0's is always written too)
  bool save_velocity = false;    // DIR/velocity.npy at the end (solver/output/frames.hpp)
  double tolerance = 0;          // > 0: pick the configuration from the tradeoff data
  std::string tradeoff_dir;      // default out/<scene name>-tradeoff
  int frames_every = 0;          // VTK frames (solver/output/vtk.hpp) every K steps; 0: none
  int checkpoint_every = 0;      // a checkpoint every K steps (the last two kept); 0: none
  std::string restart;           // continue from this checkpoint
  std::string chosen;            // set by --tolerance: the configuration run, and why
  std::string schedule;          // "phases" (the default, also empty) or "streamed"
  std::string central_memory;    // --central-memory SIZE: the lattice in files (streamed)
  std::string store;             // their directory (default: the output directory)
  bool keep_store = false;       // leave the store's files at the end
};

// --schedule and --central-memory checked, and the plane store they ask for (files under
// `store` or `out`, the ring that fits). input_error otherwise.
bool streamed_schedule(const std::string& schedule);
store_options store_for(const run_options& o, const std::filesystem::path& out, int grid,
                        std::size_t elem, int threads);

int run_command(const run_options& o);

struct resume_point;  // solver/output/checkpoint.hpp
// The run's scene: the file's (with --set), or a restart's copy of it (no file read).
scene run_scene(const run_options& o);
// --restart FILE: opens the checkpoint and takes from it the scene, its overrides, precision and
// kernels into `o`; the checkpoint must belong to the scene file as it is now (input_error).
resume_point open_restart(run_options& o);

// The scene's fibers (relax: the torus relaxed, on `ranks` if given: a collective call), the
// step configuration it implies, and the check that one rank's part fits in memory with the
// other ranks of its machine (input_error otherwise; `copies` solvers at once; lattice = false:
// the lattice is in files, --central-memory, only the fibers count): shared by run and
// bench-step (solver/commands/setup.cpp).
std::vector<group_init> scene_fibers(const scene& sc, bool relax = true, slabs* ranks = nullptr);
step_config scene_config(const scene& sc, bool simd, bool streamed = false);
inline bool relaxes(const scene& sc) { return sc.kind == "torus" && sc.torus.relax_time > 0; }
// The run command's options checked (input_error otherwise).
void check_options(const run_options& o);
void check_memory(const scene& sc, std::size_t elem, const std::vector<group_init>& init,
                  int copies = 1, bool lattice = true, slabs* ranks = nullptr);

}  // namespace ff
