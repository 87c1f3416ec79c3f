// `fiberflow bench-step`: full-step timing runs over grids, thread counts and precisions.
#pragma once
#include <string>
#include <vector>

namespace ff {

struct bench_options {
  std::vector<int> grids{32, 64, 128};
  std::vector<int> threads{1, 2};
  std::vector<std::string> precision{"double"};
  std::vector<std::string> schedule{"phases"};  // phases, streamed or both (timed in turns)
  std::string scene = "torus";                  // the built-in torus, or a scene file
  int steps = 0;                                // timed steps; 0: by grid (at least 8)
  int warmup = 3;                               // untimed steps first
  std::string out;                              // JSON file; none: the table on stdout only
  std::vector<std::string> zlines{"pipeline"};  // MPI: the z-lines by pipeline and/or transposes
};

int bench_step_command(const bench_options& o);

}  // namespace ff
