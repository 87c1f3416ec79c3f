// The step as phases, one after another, each a parallel region over independent instances of
// the lattice (planes, lines, Fourier rows; points for the interaction): (44)-(54) in the
// paper's order. The same arithmetic as the streamed schedule, bit for bit.
//
// What a phase may reuse is told by stamps, not flags: the velocity u gets a new stamp whenever
// it changes, and a derived array (u^n's copy, u's vector potential, u's ghost planes, the
// fluid's pressure) records the stamp of the u it was made from; it is used only while the two
// agree. A stamp cannot go stale: nothing but a change of u moves it.
#pragma once
#include <array>
#include <memory>
#include <vector>

#include "solver/step/implicit.hpp"
#include "solver/step/phases_lattice.hpp"

namespace ff {

template <class T>
class phases_step : public phases_lattice<T> {
  using L = phases_lattice<T>;
  using L::a_, L::cfg_, L::dt_, L::g_, L::nt_, L::p_, L::parts_, L::rhs_, L::un_;

 public:
  using L::u;

  phases_step(const step_config& cfg, int threads, partition<T>& parts) : L(cfg, threads, parts) {
    if (cfg.coupling == coupling_kind::implicit)
      im_ = std::make_unique<implicit_coupling<T>>(cfg.implicit, g_, dt_, nt_, parts);
  }

  // One step (44)-(54). Returns the Newton iterations (max over fibers), -1 if Newton failed,
  // -2 if the implicit coupling's Krylov solve did not converge.
  int step(ib_fibers<T>& fib, timer& t) {
    if (this->src_ && this->src_->moving()) move_sources(fib);  // to their points' X^n
    double c0 = markers_seconds();
    fib.route();  // X^n by plane, sorted (the plane owners' markers)
    t.lap(ph_update), t.shift(ph_update, ph_comm, markers_seconds() - c0);
    interpolate(fib, t);  // (45): U^n = sum u^n delta_h(x - X^n) h^3
    fib.predict();        // X0 = X^n + dt U^n
    c0 = markers_seconds();
    const int its = fib.implicit_forces();  // (44)-(47), (55): f* by Newton (to the markers)
    t.lap(ph_newton), t.shift(ph_newton, ph_comm, markers_seconds() - c0);
    if (its < 0) return its;
    if (im_) fib.coupling_point(), t.lap(ph_krylov);  // implicit: and the last correction's
    if (un_of_ != stamp_) this->save_un();  // u^n convects the sweeps (else the projection's)
    t.lap(ph_adi_x);
    ++stamp_;                 // u changes from here on
    spread_forces(fib, u);    // (48)-(49): u = u^n + dt/rho F*, by plane owners
    this->add_body_force(u);  // and the fluid's body force, if any
    t.lap(ph_spread);
    this->sweep(0, u), t.lap(ph_adi_x), this->sweep(1, u), t.lap(ph_adi_y);  // (50)
    this->zsweep(u, t);
    const T* phi =
        fib.curl() && this->src_ && this->src_->loaded() ? force_potential(fib) : nullptr;
    this->project(t, u, p_, !im_, true, this->src_time_, phi);  // (51)-(53), D.u = s
    un_of_ = im_ ? -1 : stamp_;  // the projection kept u^{n+1} as the next u^n
    interpolate(fib, t);         // (54): U = interp(u^{n+1}, X^n)
    if (im_) {                   // U, u^{n+1}, p with F at X^{n+1} (implicit.hpp)
      const auto respond = [&](vec_field<T>& v, scalar_field<T>& q) {
        response(fib, v, q, t), interpolate_response(fib, v, t);
      };
      if (im_->solve(fib, u, p_, un_, respond, t) < 0) return -2;
      if (im_->iterations() > 0) ++stamp_;  // u changed
      un_of_ = stamp_;                      // the solve left un_ = u
    }
    if (fib.curl()) keep_xn(fib);  // for the fluid's pressure (physical_pressure)
    fib.markers().advance(dt_);    // X^{n+1} = X^n + dt U (the owners')
    t.lap(ph_update);
    step_of_ = stamp_;  // p_, X^n and the forces kept: this step's
    return its;
  }

  // The sources that follow a fiber point: each at its point's X^n plus its offset
  // (lattice_sources::move).
  void move_sources(ib_fibers<T>& fib) {
    const std::vector<source_spec>& sp = this->src_->specs();
    for (std::size_t j = 0; j < sp.size(); ++j)
      if (sp[j].moves()) {
        double x[3];
        fib.point_position(sp[j].follow_group, sp[j].follow_fiber, int(sp[j].follow.point), x);
        for (int c = 0; c < 3; ++c) x[c] += sp[j].offset[c];
        this->src_->move(j, x);
      }
  }

  // The fluid's pressure. The divergence-free pair's lattice force M g is divergence-free, so
  // the solve's p holds none of the fibers' load. That part is phi, L phi = D.(S f): S the
  // paper's spreading (delta_h) of the step's forces at X^n, L = D.G the projection's operator,
  // phi the potential of the gradient part of S f that the pair leaves out. The fluid's pressure
  // is p + phi, made once a step when an output first reads it (the state is untouched). A
  // collective call when the lattice has several parts: every part reads it at once.
  const scalar_field<T>& physical_pressure(ib_fibers<T>& fib) {
    if (!fib.curl() || step_of_ != stamp_ || p_of_ == stamp_) return p_;
    marker_set<T>& mk = fib.lattice();
    for (int c = 0; c < 3; ++c) total_f_[c].assign(mk.f[c].begin(), mk.f[c].end());
    if (im_) {  // the force at the solution: F* + the guess's + dq ds K(Z0) d
      const std::vector<T>& d = im_->correction();
      const std::size_t n = d.size() / 3, nm = mk.f[0].size();  // (every lattice marker's)
      wkd_.resize(3 * nm);
      const T* z[3] = {d.data(), d.data() + n, d.data() + 2 * n};
      T* out[3] = {wkd_.data(), wkd_.data() + nm, wkd_.data() + 2 * nm};
      fib.coupling_jacobian(z, out);
      for (int c = 0; c < 3; ++c)
        for (std::size_t m = 0; m < std::size_t(mk.count); ++m) total_f_[c][m] += out[c][m];
    }
    swap_xf(mk);  // X^n and the force in the markers, X^{n+1} and mk.f kept aside
    this->spread_by_owners(fib, a_, T(1), true, true);
    swap_xf(mk);
    a_of_ = -1;
    this->ghosts({a_[0], a_[1], a_[2]}, 1, 1);
    this->divergence(T(1), a_);  // rhs_ = D.(S f), then phi into rhs_
    this->solve_poisson(rhs_.data(), nullptr);
    if (cfg_.spectrum_in_un && !im_) un_of_ = -1;  // the spectrum lived in u^n's arrays
    this->by_planes([&](int, int k0, int k1) {
      for (index_t q = g_.slot(k0); q < g_.slot(k0) + (k1 - k0) * g_.sz; ++q) p_.v[q] += rhs_.v[q];
    });
    this->ghosts({p_.data()}, 1, 1);  // as the projection leaves them (the frames' pieces)
    p_of_ = stamp_;
    return p_;
  }

  // Per plane: sum |u|^2 and its max, max |D.u|.
  void energy_planes(std::vector<double>& sum, std::vector<double>& max) {
    this->over_planes(sum, max, [&](index_t q) {
      return double(u.c[0][q]) * u.c[0][q] + double(u.c[1][q]) * u.c[1][q] +
             double(u.c[2][q]) * u.c[2][q];
    });
  }
  void divergence_planes(std::vector<double>& sum, std::vector<double>& max) {  // |D.u - s|
    u_ghosts();
    this->divergence(T(1), u);
    if (this->src_)
      this->by_planes([&](int, int k0, int k1) {
        this->src_->add(this->src_->strengths(), -1.0, rhs_.data(), k0, k1);
      });
    this->over_planes(sum, max, [&](index_t q) { return double(std::abs(rhs_.v[q])); });
  }

  void velocity_changed() { ++stamp_; }
  // Whether p_ is the state's: a step made it (not a construction, a restore or a new u).
  bool pressure_current() const { return step_of_ == stamp_; }
  // The divergence-free pair's p holds none of the fibers' load: its potential phi, L phi =
  // D.(S f*) at X^n (physical_pressure's), into a_[0] for the loads' pressures (a_ is free from
  // the spreading to the interpolation; the spectrum may live in u^n's arrays, free too).
  const T* force_potential(ib_fibers<T>& fib) {
    this->spread_by_owners(fib, a_, T(1), true, true);
    a_of_ = -1;
    this->ghosts({a_[0], a_[1], a_[2]}, 1, 1);
    this->divergence(T(1), a_);
    this->solve_poisson(a_[0], nullptr);
    return a_[0];
  }
  // u's ghost planes current (a collective call when the lattice has several parts; p's are,
  // after a projection).
  void refresh_ghosts() { u_ghosts(); }
  const implicit_coupling<T>* coupling() const { return im_.get(); }
  implicit_coupling<T>* coupling() { return im_.get(); }

 private:
  void keep_xn(ib_fibers<T>& fib) {  // X^n of the lattice's markers, before the update
    const marker_set<T>& mk = fib.lattice();
    xn_[0].assign(mk.x.begin(), mk.x.end()), xn_[1].assign(mk.y.begin(), mk.y.end());
    xn_[2].assign(mk.z.begin(), mk.z.end());
  }
  void swap_xf(marker_set<T>& mk) {  // the markers' X and f <-> X^n and the total force
    std::swap(mk.x, xn_[0]), std::swap(mk.y, xn_[1]), std::swap(mk.z, xn_[2]);
    for (int c = 0; c < 3; ++c) std::swap(mk.f[c], total_f_[c]);
  }
  double markers_seconds() const { return parts_.seconds(ex_markers); }
  void u_ghosts() {
    if (ghosts_of_ == stamp_) return;
    this->ghosts({u[0], u[1], u[2]}, 1, 2);
    ghosts_of_ = stamp_;
  }
  // U at the markers: (41), or the divergence-free pair from the potential of u (kept until u
  // changes: the step's (54) serves the next step's (45)).
  void interpolate(ib_fibers<T>& fib, timer& t) {
    if (fib.curl() && a_of_ != stamp_)
      this->potential_of(view(std::as_const(u)), mean_), a_of_ = stamp_, t.lap(ph_potential);
    if (!fib.curl()) u_ghosts(), t.lap(ph_comm);
    const double c0 = markers_seconds();
    ++this->ops.interpolations;
    if (fib.curl() && this->src_)  // and the sources' potential flow, which M does not see
      fib.interpolate_lattice(
          view(std::as_const(a_)), mean_, true,
          [&](double x, double y, double z, double* v) { this->src_->flow(x, y, z, v); });
    else if (fib.curl())
      fib.interpolate_lattice(view(std::as_const(a_)), mean_);
    else
      fib.interpolate_lattice(view(std::as_const(u)));  // U to the points' owners
    t.lap(ph_interp), t.shift(ph_interp, ph_comm, markers_seconds() - c0);
  }
  // The implicit coupling's products: the markers' U = J v from a response v, by the step's
  // interaction (divfree: from v's potential, in a_, which then holds no longer u's).
  void interpolate_response(ib_fibers<T>& fib, vec_field<T>& v, timer& t) {
    ++this->ops.interpolations;
    if (fib.curl()) {
      T mean[3];
      this->potential_of(view(std::as_const(v)), mean), a_of_ = -1, t.lap(ph_potential);
      fib.interpolate_lattice(view(std::as_const(a_)), mean, false);
    } else {
      this->ghosts({v[0], v[1], v[2]}, 1, 2), t.lap(ph_comm);  // the interpolation's
      fib.interpolate_lattice(view(std::as_const(v)), nullptr, false);
    }
    t.lap(ph_interp);
  }
  // (48)-(49): w += dt/rho F*. The divergence-free pair spreads g into a_, then w += dt/rho
  // (M g + sum f), the sum added as M's inverse transforms leave each plane.
  void spread_forces(ib_fibers<T>& fib, vec_field<T>& w) {
    const T scale = T(cfg_.dt / cfg_.rho);
    if (!fib.curl()) return this->spread_by_owners(fib, w, scale, false);
    this->spread_by_owners(fib, a_, scale, true);
    a_of_ = -1;
    T fs[3];
    this->force_sum(fib, fs);
    for (T& f : fs) f *= scale;
    this->apply_m(view(std::as_const(a_)), view(w), nullptr, fs);
  }
  // v = the fluid step's response to the markers' forces mk.f alone, A(dt/rho S f): spreading
  // at X^n, the sweeps convected by u^n, the projection (q its pressure). Linear in f.
  void response(ib_fibers<T>& fib, vec_field<T>& v, scalar_field<T>& q, timer& t) {
    this->by_planes([&](int, int k0, int k1) {
      for (int s = 0; s < 3; ++s)
        std::fill(v[s] + g_.slot(k0), v[s] + g_.slot(k0) + (k1 - k0) * g_.sz, T(0));
    });
    t.lap(ph_krylov);
    spread_forces(fib, v), t.lap(ph_spread);
    this->sweep(0, v), t.lap(ph_adi_x), this->sweep(1, v), t.lap(ph_adi_y);
    this->zsweep(v, t, q.data());  // (the factors in q and rhs_, the step's p kept)
    this->project(t, v, q, false);
  }

  T mean_[3] = {0, 0, 0};  // u's mean, with a_
  // The stamp of u, and of the u each derived array was made from (-1: none).
  long stamp_ = 0, un_of_ = -1, a_of_ = -1, ghosts_of_ = -1, p_of_ = -1;
  long step_of_ = -1;  // the state a step made (p_, X^n and the forces kept are its own)
  std::array<aligned_vector<T>, 3> xn_, total_f_;  // divfree: X^n and the force, for it
  aligned_vector<T> wkd_;                          // and the implicit correction's force
  std::unique_ptr<implicit_coupling<T>> im_;       // the implicit coupling's solver (or none)
};

}  // namespace ff
