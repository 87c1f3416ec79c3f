// `fiberflow tradeoff`: error against cost over grids, precisions, dt scalings, kernels and
// beta; `fiberflow stability`: the stable region in (stiffness, dt) for several beta; and the
// choice of `run --tolerance E` from the tradeoff data.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "solver/commands/run.hpp"

namespace ff {

struct study_options {
  std::string scene;
  std::vector<std::string> sets;  // --set key=value overrides, passed to every run
  std::string out;                // default out/<scene name>-tradeoff (or -stability)
  bool quick = false;             // the small version (tests)
  int threads = 2;
  std::string schedule;           // of every run: phases (default) or streamed
  std::string coupling = "both";  // the couplings studied: paper, implicit or both
  bool list = false;              // tradeoff: print the configurations' ids, run none
};

int tradeoff_command(const study_options& o);
int stability_command(const study_options& o);

// The default tradeoff directory of a scene: out/<scene name>-tradeoff.
std::string default_tradeoff_dir(const std::string& scene, const std::vector<std::string>& sets);

// The cheapest "ok" configuration of `runs` (tradeoff.json) whose error_L2 is at most `tol`,
// and the one-line reason; throws input_error when none is.
nlohmann::json pick_configuration(const nlohmann::json& runs, double tol, std::string& why);

// run --tolerance E: the cheapest configuration of the tradeoff data within E, added to `o` as
// overrides (grid, dt, beta, kernel; precision), with the reason in o.chosen. Runs the tradeoff
// first when its data are absent; returns its exit status if that fails, else 0.
int apply_tolerance(run_options& o);

}  // namespace ff
