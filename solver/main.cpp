// fiberflow: the immersed-boundary method of Peskin & McQueen (1989).
#include <CLI/CLI.hpp>
#include <iostream>

#include "solver/run.hpp"
#include "solver/scene.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "fiberflow: elastic fibers in a viscous incompressible fluid (Peskin & McQueen 1989)"};
  app.require_subcommand(1);
  ff::run_options ro;
  CLI::App* run =
      app.add_subcommand("run", "Run a scene; writes DIR/diagnostics.csv and DIR/summary.json");
  run->add_option("scene", ro.scene, "Scene file (TOML)")->required();
  run->add_option(
         "--set", ro.sets,
         "Override a scene key: --set grid=32 --set fluid.mu=0.1 --set fibers.0.stiffness=2")
      ->take_all()
      ->allow_extra_args(false);
  run->add_option("--out", ro.out, "Output directory (default out/<scene name>)");
  run->add_option("--threads", ro.threads, "OpenMP threads (default: OpenMP's choice)");
  run->add_option("--steps", ro.steps, "Time steps (overrides the scene's 'steps')");
  run->add_option("--precision", ro.precision, "double or float")->capture_default_str();
  run->add_option("--kernels", ro.kernels, "simd (vectorized) or ref (scalar reference)")
      ->capture_default_str();
  run->add_option("--diag-every", ro.diag_every, "Diagnostics row every K steps")
      ->capture_default_str();
  run->add_flag("--quiet", ro.quiet, "No progress line");
  run->footer("Scene keys:\n" + ff::scene_keys_help() +
              "\nExit status: 0 ok, 2 bad input, 3 unstable run (blow-up detected).");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::cerr << "fiberflow: error: " << e.what() << " (see fiberflow run --help)\n";
    return ff::exit_bad_input;
  }
  if (*run) return ff::run_command(ro);
  return 0;
}
