// From a scene to what a run needs: its fibers, its step configuration, the memory check.
#include <unistd.h>

#include <cstdio>

#include "solver/run.hpp"

namespace ff {

void check_memory(const scene& sc, std::size_t elem, const std::vector<group_init>& init) {
  size_t points = 0;
  for (const auto& g : init) points += size_t(g.nf) * g.np;
  const grid_shape g = elem == 4 ? make_shape<float>(sc.grid) : make_shape<double>(sc.grid);
  const double words = 8.0 * g.size() + 1.0 * sc.grid * sc.grid * (sc.grid + 2) + 40.0 * points;
  const double need = words * elem;
  const double have = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
  if (need > 0.8 * have) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "grid %d needs about %.1f GiB, more than 80%% of this machine's %.1f GiB",
                  sc.grid, need / (1 << 30), have / (1 << 30));
    throw input_error(buf);
  }
}

std::vector<group_init> scene_fibers(const scene& sc) {
  if (sc.kind == "torus") return build_torus(sc.torus, sc.grid);
  std::vector<group_init> init;
  for (const auto& f : sc.fibers)
    for (auto& g : read_fiber_file(f)) init.push_back(std::move(g));
  return init;
}

step_config scene_config(const scene& sc, bool simd) {
  step_config cfg;
  cfg.n = sc.grid, cfg.dt = sc.dt_or_default(), cfg.beta = sc.beta_or_default();
  cfg.rho = sc.rho, cfg.mu = sc.mu, cfg.kernel = sc.kernel;
  cfg.newton_tol = sc.newton_tol;  // 0: the solver's default for T
  cfg.newton_max_iter = sc.newton_max_iter;
  cfg.newton_fixed_point = sc.newton_fixed_point;
  cfg.simd = simd;
  return cfg;
}

}  // namespace ff
