// The phases of a step, their timer, and the step's configuration.
#pragma once
#include <array>
#include <chrono>

#include "kernels/delta.hpp"
#include "solver/scene/scene.hpp"

namespace ff {

enum phase {
  ph_interp,
  ph_newton,
  ph_spread,
  ph_adi_x,
  ph_adi_y,
  ph_adi_z,
  ph_fft,
  ph_zsolve,
  ph_project,
  ph_update,
  ph_potential,  // the divergence-free interaction's vector potentials (Poisson solves)
  ph_pass1,      // the streamed passes: spreading, x- and y-sweeps, z-elimination
  ph_pass2,      // z back substitution, divergence, 2D FFT, Poisson elimination
  ph_pass3,      // Poisson back substitution, inverse FFT, gradient, both interpolations
  ph_comm,       // the exchanges between the lattice's parts (transposes, ghost planes, markers)
  ph_krylov,     // the implicit coupling's Krylov vectors and preconditioner (its fluid
                 // solves are timed in the fluid phases)
  ph_count
};
inline const char* phase_name(int p) {
  static const char* names[] = {"interpolation",
                                "fiber_forces",
                                "spreading",
                                "adi_x",
                                "adi_y",
                                "adi_z",
                                "poisson_fft",
                                "poisson_zsolve",
                                "projection",
                                "fiber_update",
                                "vector_potential",
                                "pass1_spread_sweeps",
                                "pass2_zback_fft",
                                "pass3_poisson_interp",
                                "communication",
                                "krylov"};
  return names[p];
}
// The phases a schedule times (the others stay 0); the vector potential only for divfree.
inline bool schedule_phase(bool streamed, int p, bool divfree = false) {
  if (p == ph_potential) return divfree && !streamed;
  if (p == ph_comm) return false;    // only with several parts (bench-step adds it there)
  if (p == ph_krylov) return false;  // only with the implicit coupling (its caller adds it)
  return streamed ? (p == ph_newton || p == ph_update || p >= ph_pass1) : p < ph_pass1;
}

// Adds the time since the last lap to a phase's total.
struct timer {
  std::array<double, ph_count>& total;
  std::chrono::steady_clock::time_point last = std::chrono::steady_clock::now();
  void lap(int phase) {
    const auto now = std::chrono::steady_clock::now();
    total[phase] += std::chrono::duration<double>(now - last).count();
    last = now;
  }
  void shift(int from, int to, double seconds) {  // seconds of phase `from` were `to`'s
    total[from] -= seconds, total[to] += seconds;
  }
};

// What the steps applied, counted where they run (each part of the lattice runs every one):
// applications of the vector potential M (divfree), Poisson solves, spreadings, interpolations.
struct op_counts {
  long vector_potential = 0, poisson_solves = 0, spreadings = 0, interpolations = 0;
};

struct step_config {
  int n = 64;
  double dt = 0, beta = 0, rho = 1, mu = 0.125;
  kernel_kind kernel = kernel_kind::cosine;
  interaction_kind interaction = interaction_kind::paper;
  double newton_tol = 0;  // in units of h; 0: by precision (1e-10 double, 1e-4 float)
  int newton_max_iter = 30;
  int newton_fixed_point = 3;  // see newton_params::fixed_point
  bool simd = true;            // kernels: simd:: (vectorized) or ref:: (the scalar reference)
  int threads = 0;             // OpenMP threads of every phase; 0: omp_get_max_threads()
  bool streamed = false;       // the schedule: phases over the lattice, or streamed passes
  coupling_kind coupling = coupling_kind::paper;
  implicit_config implicit;
  bool convection = true;  // false: the Stokes limit (no u^n . grad u in the sweeps)
  // The Poisson spectrum in u^n's arrays (one lattice array less; not with the implicit
  // coupling): the ranks' choice, where memory is what limits a run (one process keeps its own,
  // a little faster: docs/scaling.md).
  bool spectrum_in_un = false;
  body_force_spec body_force;        // the fluid's force besides the fibers' (none by default)
  std::vector<source_spec> sources;  // [[sources]]: D.u = s (phases schedule, paper's interaction)
};

}  // namespace ff
