// `fiberflow run`: a scene from its file to diagnostics.csv and summary.json.
#pragma once
#include <string>
#include <vector>

namespace ff {

enum exit_code { exit_ok = 0, exit_bad_input = 2, exit_unstable = 3 };

struct run_options {
  std::string scene;              // scene file
  std::vector<std::string> sets;  // --set key=value overrides
  std::string out;                // output directory; default out/<scene name>
  int threads = 0;                // 0: OpenMP's default
  int steps = -1;                 // overrides the scene's steps when >= 0
  std::string precision = "double";
  std::string kernels = "simd";  // "simd" or "ref": the implementation of every kernel
  int diag_every = 1;            // a diagnostics row every k steps (and the last)
  bool quiet = false;            // no progress line
};

int run_command(const run_options& o);

}  // namespace ff
