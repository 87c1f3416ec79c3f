// One configuration of a scene run as `fiberflow run` in a child process: a fresh address space,
// so that its peak memory is its own and a crash (there should be none) cannot take the caller
// down. Shared by `tradeoff` and `stability`.
#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace ff {

struct trial_result {
  int exit_status = -1;    // the child's exit status; -1 when it was killed by a signal
  int signal = 0;          // the signal that killed it, if any
  double peak_rss_mb = 0;  // the child's VmHWM (from its summary.json; 0 if it wrote none)
  nlohmann::json summary;  // its summary.json (null when it wrote none)
};

// Runs `fiberflow run <args> --out DIR --quiet`, stdout and stderr into DIR/run.log.
trial_result run_trial(const std::vector<std::string>& args, const std::filesystem::path& dir);

// The one-line status of a trial for the JSON lists: "ok", "unstable", "bad input" or
// "crashed (signal N)".
std::string trial_status(const trial_result& r);

}  // namespace ff

namespace ff {

// A number as `--set` takes it, to the last bit.
std::string exact(double v);
// A number for a message: 4 significant digits.
std::string readable(double v);

// Draws `tools/<script> DIR` with the system's Python (Debian's matplotlib); false when it
// could not (the data are written regardless).
bool draw_with(const std::string& script, const std::filesystem::path& dir);

}  // namespace ff
