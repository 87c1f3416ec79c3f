// Scenes: TOML files describing the fluid, the fibers and the run; checked before anything runs.
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

#include "kernels/delta.hpp"
#include "kernels/tension.hpp"

namespace ff {

// How the fiber force is coupled to the fluid: the paper's (44)-(47) (f* by Newton on a local
// model of the fluid, then the fluid step), or implicit (f at X^{n+1} itself, by Newton-Krylov
// on the positions with the fluid step in each product: solver/step/implicit.hpp).
enum class coupling_kind { paper, implicit };
inline const char* coupling_name(coupling_kind c) {
  return c == coupling_kind::paper ? "paper" : "implicit";
}
struct implicit_config {
  // Stop when the mismatch Z - X^{n+1} (Z: where F is taken) has rms <= tol h and 2-norm <=
  // rtol times the paper step's (after the guess).
  double tol = 1e-2;
  double rtol = 0.75;
  int max_iter = 50;  // Krylov iterations (each a fluid solve) before the step fails
  int restart = 10;   // GMRES restart length (at most this many fluid fields are kept)
  // The linear preconditioner's local fluid response: the paper's Newton matrix (76) with lam =
  // dt^2 beta dq ds (3/(8h))^3 / rho as in (46), this beta; 0: none.
  double beta = 0;
  bool guess = true;  // start from the last step's correction (its force in the paper's step)
};

// Bad input: reported on one line, exit status 2.
struct input_error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A contractile fiber's activation a(t) in [0, 1], and how it acts on the law (tension.hpp):
// the slack law's rest stretch t0 (1 - rest_shortening a), and an active tension a k_a t^2 added
// to the passive one. Either keeps (58)-(61) at every a.
// A table's value at time: linear between its rows (t increasing, not empty), held beyond its
// ends (activation tables, sources' strengths and reservoirs' pressures).
double table_at(const std::vector<double>& t, const std::vector<double>& v, double time);

struct activation_spec {
  double period = 0;  // > 0: a periodic beat (rise over `contraction`, fall over `relaxation`)
  double contraction = 0, relaxation = 0;
  double phase = 0;          // the beat's start in the period, as a fraction of it
  std::vector<double> t, a;  // or a table: t increasing, a linear between, held beyond its ends
  double rest_shortening = 0, active_stiffness = 0;
  double phase_per_fiber = 0;  // fibers scenes: fiber id i's beat starts at phase + i * this
  bool on() const { return period > 0 || !t.empty(); }
  double value(double time) const;  // a(time)
  double rate(double time) const;   // da/dt (a table's: its segment's slope)
};

// Points of a [[fibers]] table's fibers held by springs: force density -kappa (X - Y) with the
// anchor Y(t) = X(0) + offset + amplitude sin(2 pi t / period) (fixed when period = 0).
struct tether_spec {
  int entry = 0;             // the [[fibers]] table
  long fiber = -1;           // a fiber id of it (-1: every fiber)
  std::vector<long> points;  // point indices (empty: all)
  double stiffness = 0;
  double amplitude[3] = {0, 0, 0}, offset[3] = {0, 0, 0};
  double period = 0;
  bool implicit = true;  // false: the tether force at the predictor X0, outside Newton's Jacobian
};

// The volume flux through lattice plane `plane` (the one nearest flux.at) of normal x, y or z
// (normal 0, 1, 2; -1: none),
// over the nodes in a window [a0, a1] x [b0, b1] of the plane's other two coordinates in
// order (x y, x z or y z; default the whole plane).
struct flux_spec {
  int normal = -1, plane = 0;
  double window[4] = {0, 1, 0, 1};
};

// [fluid.body_force]: a force per unit volume f(x) = amplitude cos(2 pi k.x + phase) on the
// fluid, added at (49) with the fibers' force (k = [0, 0, 0]: a uniform force).
struct body_force_spec {
  double amplitude[3] = {0, 0, 0};
  int wavenumber[3] = {0, 0, 0};
  double phase = 0;
  bool on() const { return amplitude[0] != 0 || amplitude[1] != 0 || amplitude[2] != 0; }
};

// [[sources]]: fluid made at `position` at the rate Q (volume per unit time; Q < 0: a sink),
// spread with delta_h (the cosine kernel, whatever `kernel` says): the projection solves
// D.u = sum Q delta_h(x - X). With `return_position` the same Q is taken out there (a pair:
// the box's fluid kept); a lone source's net rate is taken out by a uniform sink (the periodic
// box's). Q is given (`strength`: a number or a table [[t, Q], ...]) or set through a
// `resistance` R by a load, solved with the projection: Q = (p_load - p_bar) / R, p_bar the
// fluid pressure averaged over the source's support, against the same over its return's (a
// pair's default, `reference = "return"`) or against the box's mean (`"mean"`; a lone
// source's). The load: a reservoir of `pressure` (a
// number or a table [[t, p]]), or a 3-element windkessel [R_p, C, R_d] that takes the outflow
// F = -Q: C dP/dt = F - P / R_d, p_load = P + R_p F. `valve`: forward flow only (Q >= 0 from a
// reservoir, F >= 0 into a windkessel).
struct source_spec {
  double position[3] = {0, 0, 0}, return_position[3] = {0, 0, 0};
  bool paired = false;
  bool against_return = false;  // p_bar less the return's (a pair's default), not the box's mean
  double strength = 0;
  std::vector<double> t, q;  // strength as a table (linear between, held beyond its ends)
  double resistance = 0;     // > 0: the load sets Q
  double pressure = 0;
  std::vector<double> pt, pp;        // the reservoir's pressure as a table
  double windkessel[3] = {0, 0, 0};  // R_p, C, R_d (C > 0: a windkessel)
  double windkessel_pressure = 0;    // P at t = 0
  bool valve = false;
  double radius = 0;  // of the support: delta_h widened to about this (0: delta_h's own 2h)
  // follow = [I, id, k]: at point k of fiber id of [[fibers]] table I (X^n each step), not at
  // `position`; table -1: fixed. The solver finds the point (group, fiber, k).
  struct point_ref {
    int table = -1;
    long fiber = -1, point = -1;
  } follow;
  double offset[3] = {0, 0, 0};              // a follower's: at the point's X^n + offset
  int follow_group = -1, follow_fiber = -1;  // the solver's group and fiber l of the point
  bool moves() const { return follow.table >= 0; }
  bool loaded() const { return resistance > 0; }
  bool has_windkessel() const { return windkessel[1] > 0; }
  double given(double time) const;      // the given strength at time
  double reservoir(double time) const;  // the reservoir's pressure at time
};

struct torus_spec {
  double major_radius = 0.25;  // R
  double minor_radius = 0;     // r of the outer layer; 0: the equilibrium sqrt(2) n R / m
  int m = 3, n = 1;            // poloidal and toroidal turns of a fiber before it closes
  int wavenumber = 3;          // bumps of the perturbation r (1 - amplitude cos(wavenumber phi))
  double amplitude = 0.05;
  law_kind law = law_kind::slack;
  double stiffness = 3400;    // calibrated: period 0.0625 at 64^3 (scenes/torus.toml)
  double rest_length = 0.93;  // slack law: rest stretch t0
  double layer_gap = 0.5;     // between the two layers, in mesh widths h
  double spacing = 0.5;       // between fibers in a layer and points on a fiber, in h
  double relax_time = 0;      // > 0: start from the unperturbed torus relaxed this long
  activation_spec activation;
};

struct fiber_file_spec {
  std::string file;  // resolved path; for inline points, "fibers[i].points" (for messages)
  std::vector<double> points;  // inline points x y z, row after row (empty: read the file)
  std::vector<long> ids;       // their fibers (empty: all fiber 0)
  std::string text;            // the file's contents, read with the scene (a checkpoint keeps it)
  law_kind law = law_kind::linear;
  double stiffness = 0;
  double spacing = 0;      // dq: transverse spacing of neighbouring fibers
  double rest_length = 0;  // slack law: rest stretch t0
  bool closed = true;      // false: open fibers (ends with one link each)
  double bending = 0;      // open fibers: bending stiffness kappa (0: none), kernels/bending.hpp
  activation_spec activation;
};

struct scene {
  std::string name, kind;  // kind: "torus" or "fibers"
  std::string text;        // the scene file's own text (a checkpoint keeps it)
  int grid = 64;
  int steps = 100;
  double dt = 0;     // 0: the paper's scaling 2^-12 (64/N)^2
  double beta = -1;  // < 0: the paper's scaling beta = dt (1 with the implicit coupling)
  double rho = 1, mu = 0.125;
  bool convection = true;  // fluid.convection = false: unsteady Stokes
  body_force_spec body_force;
  kernel_kind kernel = kernel_kind::cosine;
  interaction_kind interaction = interaction_kind::paper;
  double newton_tol = 0;  // 0: by precision (1e-10 h in double, 1e-4 h in float)
  int newton_max_iter = 30;
  int newton_fixed_point = 3;  // fixed-point first iterations (see newton_params)
  coupling_kind coupling = coupling_kind::paper;
  implicit_config implicit;  // its tolerances (coupling = implicit)
  torus_spec torus;
  std::vector<fiber_file_spec> fibers;
  std::vector<tether_spec> tethers;
  std::vector<source_spec> sources;
  int chamber = -1;  // [chamber] fibers: the [[fibers]] table of the chamber's rings (-1: none)
  flux_spec flux;
  double h() const { return 1.0 / grid; }
  double dt_or_default() const { return dt > 0 ? dt : paper_dt(grid); }
  // The paper's beta = dt; with the implicit coupling 1, the fluid's local response (the
  // predictor its Krylov iteration corrects: docs/implicit.md).
  double beta_or_default() const {
    return beta >= 0 ? beta : coupling == coupling_kind::implicit ? 1.0 : dt_or_default();
  }
  static double paper_dt(int n) { return (1.0 / 4096) * (64.0 / n) * (64.0 / n); }
};

// A message as one printable line: control bytes (a newline, a NUL of a binary file) as \xNN.
std::string one_line(const std::string& message);
// Why `path` cannot be read as a `what` file ("'P' is a directory, not a W file", "'P' is not a
// regular file", "'P' not found"), or "" when it is a regular file.
std::string unreadable_file(const std::string& path, const std::string& what);
// Reads a scene file, applies `--set key=value` overrides, checks every key and value.
scene load_scene(const std::string& path, const std::vector<std::string>& overrides);
// The same from the file's text (path: for messages and relative fiber files). fiber_texts: the
// [[fibers]] tables' files' contents, in table order (a checkpoint's), instead of the files.
scene scene_from_text(const std::string& text, const std::string& path,
                      const std::vector<std::string>& overrides,
                      const std::vector<std::string>* fiber_texts = nullptr);

// The torus scene with every key at its default (those of scenes/torus.toml) at lattice size grid.
scene builtin_torus(int grid);

// The documented scene keys, one line each, for --help.
std::string scene_keys_help();
// The candidate nearest name by edits (insert, delete, substitute, swap two neighbours: "gird"
// is 1 from "grid"), if at most 2 and under half the name; else "". The "did you mean" of an
// unknown scene key or option.
std::string nearest(const std::string& name, const std::vector<std::string>& candidates);

const char* law_name(law_kind k);
const char* kernel_name(kernel_kind k);
const char* interaction_name(interaction_kind k);

}  // namespace ff
