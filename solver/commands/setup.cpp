// From a scene to what a run needs: its fibers (the torus relaxed on the run's ranks), its step
// configuration, the memory check of one rank's part.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "solver/commands/run.hpp"
#include "solver/output/summary.hpp"
#include "solver/ranks/ib_solver.hpp"

namespace ff {

void check_memory(const scene& sc, std::size_t elem, const std::vector<group_init>& init,
                  int copies, bool lattice, slabs* ranks) {
  const int P = ranks ? ranks->size() : 1;
  const grid_shape g = elem == 4 ? make_shape<float>(sc.grid) : make_shape<double>(sc.grid);
  // A rank's planes: its slab's largest share and the ghost planes (and the z-lines' 27 plane
  // buffers besides).
  const double planes = P > 1 ? (sc.grid + P - 1) / P + 3 : sc.grid;
  size_t points = 0, own = 0;
  for (const auto& gi : init) points += size_t(gi.nf) * gi.np;
  if (P > 1) {  // the largest share of Newton's items (lanes of 8), and the markers its planes see
    const fiber_share sh(init, 8, P);
    for (const auto& of : sh.of) {
      size_t n = 0;
      for (const auto& p : of) n += size_t(p.l1 - p.l0) * init[p.group].np;
      own = std::max(own, n);
    }
  } else {
    own = points;
  }
  const double markers = double(points) * std::min(1.0, planes / sc.grid);
  // the implicit coupling keeps up to min(restart, max_iter) products' velocity and pressure,
  // and about 12 Krylov vectors of 3 coordinates a point per product
  const int kept = sc.coupling == coupling_kind::implicit
                       ? std::min(sc.implicit.restart, sc.implicit.max_iter)
                       : 0;
  const double buffers = P > 1 ? 27.0 * double(g.sz) : 0.0;
  const double per_source = double(sc.sources.size());  // each a unit pressure response
  const double words =
      (lattice ? (12.0 + 4.0 * kept + per_source) * double(g.sz) * planes + buffers : 0.0) +
      (40.0 + (kept > 0 ? 12.0 * (kept + 1) : 0.0)) * double(own) + 10.0 * markers;
  const int here = ranks ? ranks->node_ranks() : 1;  // the ranks sharing this machine
  const double need = words * elem * copies;
  const double have = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
  if (need * here > 0.8 * have) {
    char buf[240];
    if (here > 1)
      std::snprintf(buf, sizeof buf,
                    "grid %d needs about %.1f GiB a rank on %d ranks of this machine, more than "
                    "80%% of its %.1f GiB (more machines, or fewer ranks on each)",
                    sc.grid, need / (1 << 30), here, have / (1 << 30));
    else
      std::snprintf(buf, sizeof buf,
                    "grid %d needs about %.1f GiB%s, more than 80%% of this machine's %.1f GiB",
                    sc.grid, need / (1 << 30),
                    copies > 1 ? " (a solver per thread count, timed in turns)" : "",
                    have / (1 << 30));
    throw input_error(buf);
  }
}

// The unperturbed torus run for torus.relax_time on the run's ranks, its fibers' positions
// taken (every rank all of them, as one process), and the bump r (1 - eps cos(w phi)) applied
// to each point's offset from the tube's centre circle.
std::vector<group_init> relaxed_torus(const scene& sc, slabs* ranks) {
  torus_spec flat = sc.torus;
  flat.amplitude = 0;
  flat.activation = {};  // relaxed passive
  std::vector<group_init> init = build_torus(flat, sc.grid);
  {
    ib_solver<double> s(scene_config(sc, true), init, {}, ranks);
    note_heap();
    const int steps = int(std::lround(sc.torus.relax_time / sc.dt_or_default()));
    for (int i = 0; i < steps; ++i) {
      double ke = 0, umax = 0;
      const bool newton = s.step() >= 0;  // (every rank the same: reduced values)
      if (newton) s.energy(ke, umax);
      if (!newton || !std::isfinite(ke) || umax * sc.dt_or_default() * sc.grid > 1)
        throw agreed_error(exit_unstable,
                           "unstable: the torus blew up while relaxing (torus.relax_time), at "
                           "step " +
                               std::to_string(i + 1),
                           io_root());
    }
    if (s.mpi()) {
      gather_positions(*s.mpi(), s.own_fibers(), s.shares(), init);
    } else {
      const auto& groups = s.own_fibers();
      for (size_t g = 0; g < init.size(); ++g)
        for (int k = 0; k < init[g].np; ++k)
          for (int l = 0; l < init[g].nf; ++l) {
            const size_t q = size_t(k) * init[g].nf + l, Q = size_t(k) * groups[g].X.ld + l;
            init[g].x[q] = groups[g].X.x[Q], init[g].y[q] = groups[g].X.y[Q];
            init[g].z[q] = groups[g].X.z[Q];
          }
    }
  }
  const double R = sc.torus.major_radius, eps = sc.torus.amplitude;
  for (group_init& gi : init)
    for (size_t q = 0; q < gi.x.size(); ++q) {
      const double dx = gi.x[q] - 0.5, dy = gi.y[q] - 0.5;
      const double phi = std::atan2(dy, dx), f = 1 - eps * std::cos(sc.torus.wavenumber * phi);
      const double w = R + f * (std::hypot(dx, dy) - R);
      gi.x[q] = 0.5 + w * std::cos(phi), gi.y[q] = 0.5 + w * std::sin(phi);
      gi.z[q] = 0.5 + f * (gi.z[q] - 0.5);
    }
  for (auto& g : init) g.activation = sc.torus.activation;  // relaxed passive, then contractile
  return init;
}

std::vector<group_init> scene_fibers(const scene& sc, bool relax, slabs* ranks) {
  if (relax && relaxes(sc)) return relaxed_torus(sc, ranks);
  return build_fibers(sc);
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
  cfg.body_force = sc.body_force;
  cfg.sources = sc.sources;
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
