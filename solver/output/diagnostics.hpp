// What `run` measures of a state: the diagnostics row (energy, divergence, the torus chambers'
// volumes and bump), and the state checksum that restart and thread-count tests compare.
#pragma once
#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "solver/output/chamber.hpp"
#include "solver/output/summary.hpp"
#include "solver/ranks/ib_solver.hpp"
#include "solver/scene/scene.hpp"
#include "solver/scene/setup.hpp"

namespace ff {

struct diag_row {
  int step;
  double t, ke, div, vout, vin, cfl, bump;
  int its;
  double flux = NAN;  // through the scene's flux plane (full rows; NaN: none)
  int krylov = -1;    // the implicit coupling's Krylov iterations (-1: the paper's coupling)
  double elastic = NAN, dissipation = NAN;  // the fibers' stored energy, mu |grad_h u|^2 (full)
  std::vector<double> length, area;         // per [[fibers]] table (full rows; fibers scenes)
  double inflow = NAN, outflow = NAN, load = NAN;  // [[sources]]: the step's rates, load pressure
  double backflow = NAN;                           // through the loaded sources, backwards
  double chamber_volume = NAN, chamber_pressure = NAN;  // [chamber] (full rows)
  double active_power = NAN;  // dE/dt at fixed positions: activation, moving anchors (full rows)
  double source_power = NAN;  // [[sources]]: the fluid's energy gained at them (full rows)
};

// A scene's [[sources]] with a load (a reservoir or a windkessel): the load_pressure column.
inline bool loaded_sources(const scene& sc) {
  for (const source_spec& s : sc.sources)
    if (s.loaded()) return true;
  return false;
}

// A scene whose fibers' stored energy changes at fixed positions (an activation, a tether's
// moving anchor): the active_power column.
inline bool powered_fibers(const scene& sc) {
  bool on = sc.kind == "torus" && sc.torus.activation.on();
  for (const auto& f : sc.fibers) on = on || f.activation.on();
  for (const auto& t : sc.tethers) on = on || t.period > 0;
  return on;
}

// The operations of the steps between two counts, per step (summary.json and bench-step's rows).
inline nlohmann::json operations_per_step(const op_counts& now, const op_counts& before,
                                          int steps) {
  const double n = std::max(1, steps);
  return {{"vector_potential", (now.vector_potential - before.vector_potential) / n},
          {"poisson_solves", (now.poisson_solves - before.poisson_solves) / n},
          {"spreadings", (now.spreadings - before.spreadings) / n},
          {"interpolations", (now.interpolations - before.interpolations) / n}};
}

// A fiber's stored energy E (its links' dq ds energy(t), closed: the closing link too, its
// tethers' dq ds kappa |X - Y|^2 / 2, its bending energy), its length, for a closed fiber the area
// it encloses (the magnitude of its vector area 1/2 sum X_k x X_k+1), and dE/dt at its positions at
// time `time` (the activation's rate times dE/da: the slack law's sigma t0 rest_shortening and k_a
// t^3 / 3 per unit reference length; a moving anchor's -kappa (X - Y).dY/dt); a: its points.
template <class T>
void fiber_measures(const fiber_group<T>& fg, int l, const double* a, double time, double out[4]) {
  const int np = fg.X.np, links = fg.open ? np - 1 : np;
  const double ds = double(fg.ds), w = double(fg.dq) * ds;
  const activation_spec& act = fg.activation;
  const double rate = act.on() ? act.rate(time) : 0.0;
  double e = 0, len = 0, va[3] = {0, 0, 0}, de = 0;
  for (int k = 0; k < links; ++k) {
    const int k1 = (k + 1) % np;
    const double d[3] = {a[k1] - a[k], a[np + k1] - a[np + k], a[2 * np + k1] - a[2 * np + k]};
    const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    e += w * fg.law.energy(r / ds), len += r;
    if (rate != 0)
      de += w * rate *
            (double(fg.law.passive(T(r / ds))) * (fg.law.kind == law_kind::slack ? fg.t0 : 0.0) *
                 act.rest_shortening +
             act.active_stiffness * std::pow(r / ds, 3) / 3);
    const double* p = a;  // X_k x X_k+1, from the fiber's first point (translation-free)
    const double x0[3] = {a[k] - p[0], a[np + k] - p[np], a[2 * np + k] - p[2 * np]};
    const double x1[3] = {a[k1] - p[0], a[np + k1] - p[np], a[2 * np + k1] - p[2 * np]};
    va[0] += x0[1] * x1[2] - x0[2] * x1[1], va[1] += x0[2] * x1[0] - x0[0] * x1[2];
    va[2] += x0[0] * x1[1] - x0[1] * x1[0];
  }
  for (int k = 0; !fg.kappa.empty() && k < np; ++k) {
    const std::size_t q = std::size_t(k) * fg.X.ld + l;
    const double dx = a[k] - double(fg.anchor.x[q]), dy = a[np + k] - double(fg.anchor.y[q]),
                 dz = a[2 * np + k] - double(fg.anchor.z[q]);
    e += w * double(fg.kappa[q]) * (dx * dx + dy * dy + dz * dz) / 2;
    const double P = q < fg.period.size() ? fg.period[q] : 0.0;
    if (P > 0) {
      const double c = 2 * M_PI / P * std::cos(2 * M_PI * time / P);
      de -= w * double(fg.kappa[q]) *
            (dx * double(fg.amp.x[q]) + dy * double(fg.amp.y[q]) + dz * double(fg.amp.z[q])) * c;
    }
  }
  if (fg.bending != T(0))  // an open fiber's kappa dq / 2 sum |D2 X|^2 / ds^3 (bending.hpp)
    e += ref::bending_energy(double(fg.bending), ds, double(fg.dq),
                             fiber_view<const double>{a, a + np, a + 2 * np, np, 1, 1}, 0);
  out[0] = e, out[1] = len, out[3] = de;
  out[2] = fg.open ? 0.0 : 0.5 * std::sqrt(va[0] * va[0] + va[1] * va[1] + va[2] * va[2]);
}

// What a row measures of the fibers: every fiber's part on the rank that owns it, summed in
// fiber order on rank 0 (the same bits for any rank count; scene/volume.cpp). The torus: its
// layers' volumes and bump; a fibers scene: each [[fibers]] table's length and enclosed area;
// every scene: the fibers' elastic energy.
template <class T>
struct torus_probe {
  const scene& sc;
  const std::vector<group_init>& init;
  std::vector<double> v;  // the fibers' parts (kept: a row each step allocates nothing)
  // The bump every step (the period needs its whole series); the rest on full rows only.
  void measure(ib_solver<T>& s, diag_row& r, bool full) {
    r.vout = r.vin = r.bump = NAN;
    if (full && sc.flux.normal >= 0) r.flux = s.flux(sc.flux.normal, sc.flux.plane, sc.flux.window);
    if (sc.kind == "torus") torus(s, r, full);
    if (!full) return;
    if (sc.chamber >= 0) {
      chamber_probe<T> c{sc.chamber, init, {}, {}};
      c.measure(s, r.chamber_volume, r.chamber_pressure);
    }
    if (sc.kind != "torus") r.length.assign(sc.fibers.size(), 0), r.area = r.length;
    r.elastic = 0, r.active_power = powered_fibers(sc) ? 0.0 : NAN;
    for (std::size_t g = 0; g < init.size(); ++g) {
      s.fiber_values(
          int(g), 4,
          [&](int, const double* a, const double*, int, double* out, const fiber_group<T>& fg,
              int l) { fiber_measures(fg, l, a, r.t, out); },
          v);
      for (std::size_t q = 0; q + 4 <= v.size(); q += 4) {  // (rank 0's: every fiber's)
        r.elastic += v[q];
        if (!std::isnan(r.active_power)) r.active_power += v[q + 3];
        if (init[g].entry >= 0)
          r.length[init[g].entry] += v[q + 1], r.area[init[g].entry] += v[q + 2];
      }
    }
  }
  void torus(ib_solver<T>& s, diag_row& r, bool full) {
    s.fiber_values(
        0, 2,
        [&](int, const double* a, const double*, int, double* out, const fiber_group<T>&, int) {
          fiber_bump(sc.torus, init[0].np, a, out[0], out[1]);
        },
        v);
    if (io_root()) r.bump = bump(v);
    if (!full) return;
    for (int g = 0; g < 2; ++g) {
      s.fiber_values(
          g, 1,
          [&](int, const double* a, const double* b, int shift, double* out, const fiber_group<T>&,
              int) { out[0] = fiber_volume6(init[g].np, a, b, shift); },
          v);
      if (io_root()) (g ? r.vin : r.vout) = volume(v);
    }
  }
  static double bump(const std::vector<double>& parts) {
    double num = 0, den = 0;
    for (std::size_t l = 0; l < parts.size(); l += 2) num += parts[l], den += parts[l + 1];
    return den > 0 ? num / den : 0.0;
  }
  static double volume(const std::vector<double>& parts) {
    double vol = 0;
    for (double p : parts) vol += p;
    return std::abs(vol) / 6;
  }
};

// The row of a solver's state after `step` (its: Newton iterations); full: with max |D.u| and the
// volumes (the energy, CFL number and bump always).
template <class T>
diag_row measure_row(ib_solver<T>& s, torus_probe<T>& probe, const step_config& cfg, int step,
                     int its, bool full) {
  diag_row r{};
  r.step = step, r.t = step * cfg.dt, r.its = its;
  if (cfg.coupling == coupling_kind::implicit) r.krylov = step > 0 ? s.krylov_iterations() : 0;
  double umax;
  s.energy(r.ke, umax);
  r.cfl = umax * cfg.dt * cfg.n;
  r.div = full ? s.max_divergence() : NAN;
  r.dissipation = full ? s.dissipation() : NAN;
  if (const auto* src = s.sources())
    r.inflow = src->inflow(), r.outflow = src->outflow(), r.load = src->load_pressure(r.t),
    r.backflow = src->backflow();
  if (full && s.sources()) r.source_power = s.source_power();
  probe.measure(s, r, full);
  return r;
}

// Why a step blew up, "" if it did not: Newton failed (its = -1; r is then not looked at), the
// implicit coupling's Krylov solve did not converge (its = -2), a non-finite velocity, or a CFL
// number above 1.
// What may hold a blow-up of that reason: said after it.
inline std::string blow_up_hint(int its) {
  if (its == -2) return " (a larger implicit.max_iter, or a smaller dt, may hold it)";
  if (its < 0) return " (a smaller beta or dt, or a larger newton.max_iter, may hold it)";
  return " (a smaller dt, or coupling = \"implicit\" for stiff fibers, may hold it)";
}
inline std::string blow_up_reason(int its, const diag_row& r) {
  if (its == -2) return "the implicit coupling's Krylov solve did not converge";
  if (its < 0) return "Newton did not converge for the fiber forces";
  if (!std::isfinite(r.ke)) return "non-finite velocity";
  if (!std::isfinite(r.cfl) || r.cfl > 1) return "CFL number " + std::to_string(r.cfl) + " > 1";
  return "";
}

// The diagnostics.csv header: the columns that apply to the scene. Every scene: step, t,
// kinetic_energy, max_div, newton_iters, cfl, elastic_energy, dissipation; the torus: its chambers'
// vol_outer, vol_inner, vol_between and the bump; a fibers scene: fibersI_length (and for closed
// fibers fibersI_area) of each [[fibers]] table I; with the implicit coupling krylov_iters; with a
// flux plane of normal x, y or z flux_x, _y, _z; with [[sources]] inflow and outflow (the sums of
// their positive rates and of their negative ones, negated) and, with a load, load_pressure.
inline std::string diag_header(const scene& sc) {
  const bool torus = sc.kind == "torus";
  std::string h = std::string("step,t,kinetic_energy,max_div") +
                  (torus ? ",vol_outer,vol_inner,vol_between" : "") + ",newton_iters,cfl" +
                  (torus ? ",bump" : "") + ",elastic_energy,dissipation" +
                  (powered_fibers(sc) ? ",active_power" : "");
  for (std::size_t i = 0; !torus && i < sc.fibers.size(); ++i)
    h += ",fibers" + std::to_string(i) + "_length" +
         (sc.fibers[i].closed ? ",fibers" + std::to_string(i) + "_area" : std::string());
  if (sc.coupling == coupling_kind::implicit) h += ",krylov_iters";
  if (sc.flux.normal >= 0) h += std::string(",flux_") + char('x' + sc.flux.normal);
  if (sc.chamber >= 0) h += ",chamber_volume,chamber_pressure";
  if (!sc.sources.empty())
    h += std::string(",inflow,outflow") + (loaded_sources(sc) ? ",load_pressure" : "") +
         ",source_power";
  return h + "\n";
}

inline void write_row(std::ofstream& f, const diag_row& r, const scene& sc) {
  auto num = [&](double v) {
    if (std::isnan(v))
      f << ",";
    else
      f << "," << v;
  };
  const bool torus = sc.kind == "torus";
  f << r.step;
  num(r.t), num(r.ke), num(r.div);
  if (torus) num(r.vout), num(r.vin), num(r.vout - r.vin);
  f << "," << r.its;
  num(r.cfl);
  if (torus) num(r.bump);
  num(r.elastic), num(r.dissipation);
  if (powered_fibers(sc)) num(r.active_power);
  for (std::size_t i = 0; !torus && i < sc.fibers.size(); ++i) {
    num(i < r.length.size() ? r.length[i] : NAN);
    if (sc.fibers[i].closed) num(i < r.area.size() ? r.area[i] : NAN);
  }
  if (r.krylov >= 0) f << "," << r.krylov;
  if (sc.flux.normal >= 0) num(r.flux);
  if (sc.chamber >= 0) num(r.chamber_volume), num(r.chamber_pressure);
  if (!sc.sources.empty()) num(r.inflow), num(r.outflow);
  if (loaded_sources(sc)) num(r.load);
  if (!sc.sources.empty()) num(r.source_power);
  f << "\n";
}

inline double rel_change(double a, double b) { return (b - a) / a; }

// FNV-1a of the velocity (component after component, plane after plane, the rows without their
// padding) and the fibers' positions. Under MPI the hash passes through the ranks in that order,
// each hashing its own planes (no plane moves), then rank 0 the gathered fibers: the same value
// as one process, on rank 0. A collective call.
template <class T>
std::string state_checksum(ib_solver<T>& s) {
  checksum c;
  const grid_shape& g = s.shape();
  slabs* w = s.mpi();
  const int r = w ? w->rank() : 0, P = w ? w->size() : 1;
  std::vector<T> plane(g.sz);
  for (int comp = 0; comp < 3; ++comp) {
    if (P > 1 && (r != 0 || comp != 0)) c.h = w->recv_word((r + P - 1) % P);
    for (int k = 0; k < g.n; ++k) {
      if (!s.holds(k)) continue;
      s.read_local_plane(comp, k, plane.data());
      for (int j = 0; j < g.n; ++j) c.add(plane.data() + g.sy * j, sizeof(T) * g.n);
    }
    if (P > 1) w->send_word(c.h, (r + 1) % P);
  }
  if (P > 1 && r == 0) c.h = w->recv_word(P - 1);
  const std::vector<group_init>& gs = s.group_shapes();
  for (std::size_t g = 0; g < gs.size(); ++g)
    for (int comp = 0; comp < 3; ++comp) {     // the fibers' X, a group's component at a time
      const T* x = s.component(int(g), comp);  // (collective; rank 0's)
      for (int k = 0; x && k < gs[g].np; ++k)
        c.add(x + size_t(k) * s.group_ld(int(g)), sizeof(T) * gs[g].nf);
    }
  if (r != 0) return "";
  return c.hex();
}

}  // namespace ff
