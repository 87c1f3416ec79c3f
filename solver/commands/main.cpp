// fiberflow: the immersed-boundary method of Peskin & McQueen (1989).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <csignal>
#include <iostream>

#include "solver/commands/bench_step.hpp"
#include "solver/commands/converge.hpp"
#include "solver/commands/run.hpp"
#include "solver/commands/tradeoff.hpp"
#include "solver/output/summary.hpp"
#include "solver/ranks/slabs.hpp"
#include "solver/scene/scene.hpp"

namespace {

// The options `tradeoff` and `stability` share.
CLI::App* add_study(CLI::App& app, const char* name, const char* what, ff::study_options& o) {
  CLI::App* c = app.add_subcommand(name, what);
  c->add_option("scene", o.scene, "Scene file (TOML)")->required();
  c->add_option("--set", o.sets, "Override a scene key for every run (as for run)")
      ->take_all()
      ->allow_extra_args(false);
  c->add_option("--out", o.out,
                std::string("Output directory (default out/<scene name>-") + name + ")");
  c->add_option("--threads", o.threads, "OpenMP threads of each run")->capture_default_str();
  c->add_flag("--quick", o.quick, "The small version (a minute or less)");
  c->add_option("--schedule", o.schedule, "phases or streamed: the schedule of every run");
  c->add_option("--coupling", o.coupling,
                "paper, implicit or both (default): the couplings studied (docs/implicit.md)")
      ->check(CLI::IsMember({"paper", "implicit", "both"}));
  return c;
}

// The first argument of sub that names none of its options, with the nearest of them:
// "unknown option '--stpes' (did you mean --steps?)"; empty if every one is known.
std::string unknown_option(const CLI::App& sub, int argc, char** argv) {
  std::vector<std::string> names;
  for (const CLI::Option* o : sub.get_options()) {
    for (const std::string& n : o->get_snames()) names.push_back("-" + n);
    for (const std::string& n : o->get_lnames()) names.push_back("--" + n);
  }
  for (int i = 2; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--") break;
    if (a.size() < 2 || a[0] != '-' || std::isdigit(static_cast<unsigned char>(a[1])) ||
        a[1] == '.')
      continue;  // a value, a negative number included
    a = a.substr(0, a.find('='));
    if (std::find(names.begin(), names.end(), a) != names.end()) continue;
    const std::string best = ff::nearest(a, names);
    return "unknown option '" + ff::one_line(a) + "'" +
           (best.empty() ? "" : " (did you mean " + best + "?)");
  }
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGXFSZ, SIG_IGN);  // a file over `ulimit -f` fails its write (EFBIG), said in a line
  CLI::App app{
      "fiberflow: elastic fibers in a viscous incompressible fluid (Peskin & McQueen 1989)"};
  app.name("fiberflow");
  app.footer(
      "Each command's options and what it writes: fiberflow COMMAND --help (fiberflow run "
      "--help lists the scene keys too).");
  app.require_subcommand(1);
  app.set_version_flag("--version", "fiberflow " + ff::version());
  ff::run_options ro;
  CLI::App* run =
      app.add_subcommand("run", "Run a scene; writes DIR/diagnostics.csv and DIR/summary.json");
  run->add_option("scene", ro.scene, "Scene file (TOML); optional with --restart");
  run->add_option(
         "--set", ro.sets,
         "Override a scene key: --set grid=32 --set fluid.mu=0.1 --set fibers.0.stiffness=2")
      ->take_all()
      ->allow_extra_args(false);
  run->add_option("--out", ro.out, "Output directory (default out/<scene name>)");
  run->add_option("--threads", ro.threads, "OpenMP threads (default: OpenMP's choice)")
      ->check(CLI::Range(1, 4096));
  run->add_option("--steps", ro.steps, "Time steps (overrides the scene's 'steps')");
  run->add_option("--precision", ro.precision, "double or float")->capture_default_str();
  run->add_option("--kernels", ro.kernels, "simd (vectorized) or ref (scalar reference)")
      ->capture_default_str();
  run->add_option("--diag-every", ro.diag_every, "Diagnostics row every K steps")
      ->capture_default_str();
  run->add_flag("--quiet", ro.quiet, "No progress line");
  run->add_option("--planes", ro.planes_every,
                  "Every K steps write DIR/frames/planes_STEP.npy (u, v, w, p on the three "
                  "coordinate planes through the centre) and fibers_STEP.npy; 0: none")
      ->capture_default_str();
  run->add_option("--planes-start", ro.planes_start, "The first such frame's step")
      ->capture_default_str();
  run->add_option("--tolerance", ro.tolerance,
                  "Run the cheapest configuration of the scene's tradeoff data (run first if "
                  "absent) whose error_L2 is at most E");
  run->add_option("--tradeoff", ro.tradeoff_dir,
                  "The tradeoff data for --tolerance (default out/<scene name>-tradeoff)");
  run->add_option("--frames", ro.frames_every,
                  "Every K steps write ParaView frames into DIR/frames/: frame_STEP.vti (velocity, "
                  "pressure; STEP zero-padded, frame_000046.vti), fibers_STEP.vtp (fibers with "
                  "tension and force), frames.pvd");
  run->add_option("--checkpoint-every", ro.checkpoint_every,
                  "Every K steps write DIR/checkpoint_STEP.ck atomically (the last two are kept)");
  run->add_option("--restart", ro.restart,
                  "Continue from a checkpoint (the scene and parameters are the checkpoint's; "
                  "--steps N: N more steps, else to the scene's steps)");
  run->add_option("--schedule", ro.schedule,
                  "phases (the default: each phase over the whole lattice) or streamed (three "
                  "passes over the z-planes through circular buffers); the same state bit for bit");
  run->add_option("--central-memory", ro.central_memory,
                  "SIZE (64M, 1G): keep the lattice's arrays in files of plane records, only "
                  "circular buffers of planes and the fibers in memory (implies --schedule "
                  "streamed; the paper's small central memory)");
  run->add_option("--store", ro.store,
                  "The directory of --central-memory's files (default: the output directory)");
  run->add_flag("--keep-store", ro.keep_store, "Leave --central-memory's files at the end");
  run->add_flag("--save-velocity", ro.save_velocity,
                "At the end write DIR/velocity.npy (float64, shape (3, N, N, N), [c][z][y][x])");
  run->footer("Scene keys:\n" + ff::scene_keys_help() +
              "\nExit status: 0 ok, 2 bad input, 3 unstable run (blow-up detected), 4 output "
              "could not be written, 130 interrupted by SIGINT, 143 by SIGTERM (the step under way "
              "finished, a checkpoint written to restart from).");
  ff::bench_options bo;
  CLI::App* bench = app.add_subcommand(
      "bench-step", "Time whole steps with their phases, against FFTW's 3D transform");
  bench->add_option("--grid", bo.grids, "Lattice sizes, e.g. 32,64,128")
      ->delimiter(',')
      ->capture_default_str();
  bench->add_option("--threads", bo.threads, "Thread counts, e.g. 1,2")
      ->delimiter(',')
      ->capture_default_str();
  bench->add_option("--precision", bo.precision, "double, float or double,float")
      ->delimiter(',')
      ->capture_default_str();
  bench
      ->add_option("--schedule", bo.schedule,
                   "phases, streamed or phases,streamed (timed in turns)")
      ->delimiter(',')
      ->capture_default_str();
  bench->add_option("--scene", bo.scene, "torus (built in) or a scene file")->capture_default_str();
  bench->add_option("--steps", bo.steps, "Timed steps (default: by grid, at least 8)");
  bench->add_option("--warmup", bo.warmup, "Untimed steps first")->capture_default_str();
  bench->add_option("--out", bo.out, "Write the results as JSON");
  bench
      ->add_option("--zlines", bo.zlines,
                   "Under mpirun: the ADI z-lines across the slabs by the pipelined recurrence "
                   "(pipeline, the only one since the ranks hold only their slabs)")
      ->delimiter(',')
      ->capture_default_str();
  bench->footer(
      "Each entry: grid, threads, schedule, precision, seconds_per_step (median), phases {name: "
      "median seconds, those of the schedule}, fft3d_seconds (in-place r2c + c2r, FFTW_MEASURE, "
      "same threads), step_over_fft3d. The thread counts and schedules of a grid are timed in "
      "turns (a solver each).");
  ff::converge_options co;
  CLI::App* conv = app.add_subcommand(
      "converge", "Run a scene at doubling grids to one time; Tables I and II by injection");
  conv->add_option("scene", co.scene, "Scene file (TOML)")->required();
  conv->add_option("--set", co.sets, "Override a scene key (as for run; grid is set per run)")
      ->take_all()
      ->allow_extra_args(false);
  conv->add_option("--grids", co.grids, "Grids, each twice the last, e.g. 32,64,128")
      ->delimiter(',')
      ->capture_default_str();
  conv->add_option("--time", co.time, "Physical time (default: 44 steps at 64^3)")
      ->capture_default_str();
  conv->add_option("--out", co.out, "Output directory (default out/converge)");
  conv->add_option("--threads", co.threads, "OpenMP threads (default: OpenMP's choice)");
  conv->add_option("--schedule", co.schedule, "phases (default) or streamed");
  conv->footer(
      "Writes DIR/convergence.json (grids, time, table1, table2, shell, steps, dt, seconds) "
      "and DIR/convergence.md. dt and beta follow the scene's scaling at each grid.");
  ff::study_options to, so;
  CLI::App* trade = add_study(app, "tradeoff",
                              "Error against cost over grid, precision, dt, kernel and beta; "
                              "writes DIR/tradeoff.json, .md and .png",
                              to);
  trade->add_flag("--list", to.list,
                  "Print the configurations' ids (tradeoff.json's \"id\"), one a line; run none");
  CLI::App* stab = add_study(app, "stability",
                             "The torus scenes' stable and unstable runs over stiffness, dt and "
                             "beta; writes DIR/stability.json, stability_fit.json and "
                             "stability.png",
                             so);
  if (argc == 1) return std::cout << app.help(), 0;  // bare: what there is to run
  const CLI::App* sub = nullptr;
  if (argv[1][0] != '-') {
    const auto subs = app.get_subcommands([&](CLI::App* c) { return c->get_name() == argv[1]; });
    if (subs.empty()) {
      std::cerr << "fiberflow: error: unknown command '" << ff::one_line(argv[1])
                << "' (run, bench-step, converge, tradeoff, stability; see fiberflow --help)\n";
      return ff::exit_bad_input;
    }
    sub = subs[0];
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    const std::string help = sub ? "fiberflow " + sub->get_name() + " --help" : "fiberflow --help";
    const std::string unknown = sub ? unknown_option(*sub, argc, argv) : "";
    std::cerr << "fiberflow: error: " << (unknown.empty() ? ff::one_line(e.what()) : unknown)
              << " (see " << help << ")\n";
    return ff::exit_bad_input;
  }
  ro.precision_given = run->count("--precision") > 0;
  ro.kernels_given = run->count("--kernels") > 0;
  if (*run) return ff::run_command(ro);
  if (*bench) return ff::bench_step_command(bo);
  if (const ff::slabs* w = ff::slabs::world(); w && w->size() > 1) {  // studies: one process
    if (w->rank() == 0)
      std::cerr << "fiberflow: error: converge, tradeoff and stability run in one process (each "
                   "configuration its own): run them without mpirun\n";
    return ff::exit_bad_input;
  }
  if (*conv) return ff::converge_command(co);
  if (*trade) return ff::tradeoff_command(to);
  if (*stab) return ff::stability_command(so);
  return 0;
}
