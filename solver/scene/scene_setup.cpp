// From a scene to what a run needs: its fibers, its step configuration, the memory check.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "solver/commands/run.hpp"
#include "solver/step/ib.hpp"

namespace ff {

void check_memory(const scene& sc, std::size_t elem, const std::vector<group_init>& init,
                  int copies, bool lattice) {
  size_t points = 0;
  for (const auto& g : init) points += size_t(g.nf) * g.np;
  const grid_shape g = elem == 4 ? make_shape<float>(sc.grid) : make_shape<double>(sc.grid);
  // the implicit coupling keeps up to min(restart, max_iter) products' velocity and pressure,
  // and about 12 Krylov vectors of 3 coordinates a point per product
  const int kept = sc.coupling == coupling_kind::implicit
                       ? std::min(sc.implicit.restart, sc.implicit.max_iter)
                       : 0;
  const double words = (lattice ? (12.0 + 4.0 * kept) * g.size() : 0.0) +
                       (40.0 + (kept > 0 ? 12.0 * (kept + 1) : 0.0)) * points;
  const double need = words * elem * copies;
  const double have = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
  if (need > 0.8 * have) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "grid %d needs about %.1f GiB%s, more than 80%% of this machine's %.1f GiB",
                  sc.grid, need / (1 << 30),
                  copies > 1 ? " (a solver per thread count, timed in turns)" : "",
                  have / (1 << 30));
    throw input_error(buf);
  }
}

// The unperturbed torus run for torus.relax_time, its fibers' positions taken, and the bump
// r (1 - eps cos(w phi)) applied to each point's offset from the tube's centre circle.
std::vector<group_init> relaxed_torus(const scene& sc) {
  torus_spec flat = sc.torus;
  flat.amplitude = 0;
  flat.activation = {};  // relaxed passive
  std::vector<group_init> init = build_torus(flat, sc.grid);
  ib_solver<double> s(scene_config(sc, true), init);
  const int steps = int(std::lround(sc.torus.relax_time / sc.dt_or_default()));
  for (int i = 0; i < steps; ++i) {
    double ke = 0, umax = 0;
    const bool newton = s.step() >= 0;
    if (newton) s.energy(ke, umax);
    if (!newton || !std::isfinite(ke) || umax * sc.dt_or_default() * sc.grid > 1)
      throw std::runtime_error("the torus blew up while relaxing (torus.relax_time), at step " +
                               std::to_string(i + 1));
  }
  const auto& groups = s.fibers();
  const double R = sc.torus.major_radius, eps = sc.torus.amplitude;
  for (size_t g = 0; g < init.size(); ++g)
    for (int k = 0; k < init[g].np; ++k)
      for (int l = 0; l < init[g].nf; ++l) {
        const size_t q = size_t(k) * init[g].nf + l, Q = size_t(k) * groups[g].X.ld + l;
        const double dx = groups[g].X.x[Q] - 0.5, dy = groups[g].X.y[Q] - 0.5;
        const double phi = std::atan2(dy, dx), f = 1 - eps * std::cos(sc.torus.wavenumber * phi);
        const double w = R + f * (std::hypot(dx, dy) - R);
        init[g].x[q] = 0.5 + w * std::cos(phi), init[g].y[q] = 0.5 + w * std::sin(phi);
        init[g].z[q] = 0.5 + f * (groups[g].X.z[Q] - 0.5);
      }
  for (auto& g : init) g.activation = sc.torus.activation;  // relaxed passive, then contractile
  return init;
}

// relax = false: the torus as built, whatever torus.relax_time says (a restart, whose positions
// come from the checkpoint, needs only the fibers' layout).
std::vector<group_init> scene_fibers(const scene& sc, bool relax) {
  if (sc.kind == "torus")
    return relax && sc.torus.relax_time > 0 ? relaxed_torus(sc) : build_torus(sc.torus, sc.grid);
  std::vector<group_init> init;
  for (size_t e = 0; e < sc.fibers.size(); ++e)
    for (auto& g : sc.fibers[e].points.empty() ? read_fiber_file(sc.fibers[e])
                                               : fibers_from_points(sc.fibers[e])) {
      g.entry = int(e);
      init.push_back(std::move(g));
    }
  apply_tethers(sc, init);
  return init;
}

step_config scene_config(const scene& sc, bool simd, bool streamed) {
  step_config cfg;
  cfg.streamed = streamed;
  cfg.n = sc.grid, cfg.dt = sc.dt_or_default(), cfg.beta = sc.beta_or_default();
  cfg.rho = sc.rho, cfg.mu = sc.mu, cfg.kernel = sc.kernel, cfg.interaction = sc.interaction;
  if (streamed && sc.interaction != interaction_kind::paper)
    throw input_error(
        "interaction = \"divfree\" runs with the phases schedule only (its vector potential "
        "needs whole spectra, which streamed passes never hold; out of core, run the paper's "
        "interaction): drop --schedule streamed and --central-memory");
  cfg.newton_tol = sc.newton_tol;  // 0: the solver's default for T
  cfg.newton_max_iter = sc.newton_max_iter;
  cfg.newton_fixed_point = sc.newton_fixed_point;
  cfg.coupling = sc.coupling, cfg.implicit = sc.implicit;
  cfg.convection = sc.convection;
  if (streamed && !sc.convection)
    throw input_error("fluid.convection = false runs with the phases schedule only");
  if (streamed && sc.coupling != coupling_kind::paper)
    throw input_error(
        "coupling = \"implicit\" runs with the phases schedule only (its Krylov products keep "
        "whole-lattice fields, which streamed passes never hold; out of core, run the paper's "
        "coupling): drop --schedule streamed and --central-memory");
  cfg.simd = simd;
  return cfg;
}

}  // namespace ff
