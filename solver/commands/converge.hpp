// `fiberflow converge`: the scene at successive grids to one time, Tables I and II.
#pragma once
#include <string>
#include <vector>

namespace ff {

struct converge_options {
  std::string scene;
  std::vector<std::string> sets;        // --set key=value overrides (grid is set per run)
  std::vector<int> grids{32, 64, 128};  // each twice the last (injection)
  double time = 44.0 / 4096;            // the paper's comparison time: 44 steps at 64^3
  std::string out;                      // default out/converge
  int threads = 0;                      // 0: OpenMP's default
  std::string schedule;                 // phases (default) or streamed
};

int converge_command(const converge_options& o);

}  // namespace ff
