// The paper's torus at 32^3 stepped in a loop of our own, printing the chamber volumes: an
// outside program on the installed fiberflow (find_package(fiberflow), fiberflow::fiberflow).
#include <cstdio>
#include <solver/api/simulation.hpp>

int main() {
  try {
    ff::simulation sim = ff::simulation::from_text("grid = 32\nsteps = 40\n", "torus.toml", {}, {});
    std::printf("step        t    vol_outer    vol_inner\n");
    for (int n = 0; n < 40; n += 5) {
      const auto d = sim.step(5);
      std::printf("%4d %8.5f %12.8f %12.8f\n", sim.steps_done(), d.at("t"), d.at("vol_outer"),
                  d.at("vol_inner"));
    }
    std::printf("state checksum %s\n", sim.state_checksum().c_str());
  } catch (const std::exception& e) {  // input_error, unstable_error: one line
    std::fprintf(stderr, "torus_volumes: %s\n", e.what());
    return 1;
  }
}
