// A run driven from a program (the C++ API and the Python module): a scene, its solver in either
// precision, steps with the blow-up checks of `run`, the state read in place, diagnostics,
// checkpoint and restart. The state and its checksum are bit for bit those of `fiberflow run`.
#pragma once
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "solver/scene/scene.hpp"

namespace ff {

// A step that blew up (non-finite velocity, CFL number above 1, Newton failure); the
// simulation is back at its last good state.
struct unstable_error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct simulation_options {
  std::string precision = "double";  // or "float"
  std::string kernels = "simd";      // or "ref"
  int threads = 0;                   // OpenMP threads of the steps; 0: OpenMP's choice
};

// A lattice array in place: element (k, j, i) (z, y, x) at data + k sz + j sy + i, in elements
// (rows and planes padded: sy > n, sz > n sy).
struct lattice_array {
  const void* data;
  int n;
  long sy, sz;
  int bytes;  // per element: 8 double, 4 float
};

class simulation {
 public:
  // A scene file with `--set` overrides, or a scene's TOML text (path: for messages and
  // relative fiber files). input_error for bad input, as the CLI's.
  static simulation from_file(const std::string& path, const std::vector<std::string>& sets,
                              const simulation_options& o);
  static simulation from_text(const std::string& toml, const std::string& path,
                              const std::vector<std::string>& sets, const simulation_options& o);
  // A checkpoint written by `run` or checkpoint(): its scene, parameters, precision and state.
  static simulation restart(const std::string& checkpoint, int threads = 0);
  simulation(simulation&&) noexcept;
  simulation& operator=(simulation&&) noexcept;
  ~simulation();

  // n steps; the diagnostics of the last. unstable_error: the state is the last good one.
  // stop (if given) is asked after each step: true ends the loop there (a consistent state,
  // its steps whole; the Python module's Ctrl-C).
  std::map<std::string, double> step(int n = 1, const std::function<bool()>& stop = {});
  std::map<std::string, double> diagnostics();  // of the current state
  int steps_done() const;
  double time() const;
  const scene& scene_of() const;
  const std::string& precision() const;
  std::string state_checksum();

  // u, v, w (c = 0, 1, 2) and the pressure (c = 3) in place; valid while the simulation lives.
  lattice_array field(int c);
  // The fiber points, fiber after fiber (x y z of each), f* and the tension of each point, and
  // each point's weight dq ds (its fiber table's spacing times the mean link length of its
  // fiber's group, the table's fibers of its size and length): point k's force is
  // forces()[k] * weights()[k].
  std::vector<double> points();
  std::vector<double> forces();
  std::vector<double> tensions();
  std::vector<double> weights();
  std::vector<int> fiber_sizes();  // points per fiber, in that order

  // Writes a checkpoint that `fiberflow run --restart` and restart() read, self-contained: the
  // scene's text and its fiber files' inside, whether the scene was a file or text.
  void checkpoint(const std::string& file);

  struct impl;

 private:
  explicit simulation(std::unique_ptr<impl> p);
  std::unique_ptr<impl> p_;
};

}  // namespace ff
