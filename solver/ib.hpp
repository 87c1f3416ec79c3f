// The immersed-boundary time step of Peskin & McQueen (1989), Eqs. (44)-(54).
#pragma once
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <vector>

#include "kernels/adi.hpp"
#include "kernels/interp.hpp"
#include "kernels/newton.hpp"
#include "kernels/poisson.hpp"
#include "kernels/spread.hpp"
#include "kernels/stencil.hpp"
#include "solver/setup.hpp"

namespace ff {

// The phases of a step, for the timing runs.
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
  ph_count
};
inline const char* phase_name(int p) {
  static const char* names[] = {"interpolation", "fiber_forces", "spreading",   "adi_x",
                                "adi_y",         "adi_z",        "poisson_fft", "poisson_zsolve",
                                "projection",    "fiber_update"};
  return names[p];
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
};

struct step_config {
  int n = 64;
  double dt = 0, beta = 0, rho = 1, mu = 0.125;
  kernel_kind kernel = kernel_kind::cosine;
  double newton_tol = 0;  // in units of h; 0: by precision (1e-10 double, 1e-4 float)
  int newton_max_iter = 30;
  bool simd = true;  // kernels: simd:: (vectorized) or ref:: (the scalar reference)
};

// A group of fibers: positions X^n, predictor X0 = X^n + dt U^n, velocity U, force f*.
template <class T>
struct fiber_group {
  fiber_block<T> X, X0, U, f;
  tension_law<T> law;
  T ds, dq;
  int offset = 0;  // its first marker
  ref::newton_work<T> work;
  simd::newton_work<T> swork;
};

template <class T>
class ib_solver {
  step_config cfg_;  // declared first: the fields below are built from g_
  T h_, dt_;
  grid_shape g_;

 public:
  ib_solver(const step_config& cfg, const std::vector<group_init>& init)
      : cfg_(cfg),
        h_(T(1) / cfg.n),
        dt_(T(cfg.dt)),
        g_(make_shape<T>(cfg.n)),
        u(g_),
        un_(g_),
        rhs_(g_),
        p_(g_),
        poisson_(g_, h_, cfg.simd),
        line_(adi_scratch_size<T>(cfg.n)) {
    int total = 0;
    for (const auto& gi : init) {
      fiber_group<T> fg;
      fg.X = fg.X0 = fg.U = fg.f = fiber_block<T>(gi.nf, gi.np);
      for (int k = 0; k < gi.np; ++k)
        for (int l = 0; l < gi.nf; ++l) {
          const size_t s = size_t(k) * gi.nf + l;
          const index_t d = fg.X.view().at(k, l);
          fg.X.x[d] = T(gi.x[s]), fg.X.y[d] = T(gi.y[s]), fg.X.z[d] = T(gi.z[s]);
        }
      fg.X.fill_padding();
      fg.law = {gi.law.kind, T(gi.law.k), T(gi.law.t0)};
      fg.ds = T(gi.ds), fg.dq = T(gi.dq);
      fg.offset = total;
      if (cfg.simd)
        fg.swork.resize(gi.np);
      else
        fg.work.resize(gi.np);
      total += gi.nf * gi.np;
      groups.push_back(std::move(fg));
    }
    mk.resize(total);
    key_.resize(total), slot_.resize(total);
  }

  // One step (44)-(54). Returns the Newton iterations (max over fibers), -1 if Newton failed.
  int step() {
    timer t{phase_seconds};
    load_markers();  // X^n and plane indices
    t.lap(ph_update);
    interpolate();  // (45): U^n = sum u^n delta_h(x - X^n) h^3
    t.lap(ph_interp);
    predict();                          // X0 = X^n + dt U^n
    const int its = implicit_forces();  // (44)-(47), (55): f* by Newton
    t.lap(ph_newton);
    if (its < 0) return its;
    save_un();        // u^n convects all three sweeps
    spread_forces();  // (48)-(49): u = u^n + dt/rho F*
    t.lap(ph_spread);
    for (int s = 0; s < 3; ++s) sweep(s), t.lap(ph_adi_x + s);  // (50)
    project(t);                                                 // (51)-(53)
    interpolate();                                              // (54): U = interp(u^{n+1}, X^n)
    t.lap(ph_interp);
    advance();  // X^{n+1} = X^n + dt U
    t.lap(ph_update);
    return its;
  }

  // Seconds spent in each phase since construction (or the last reset).
  std::array<double, ph_count> phase_seconds{};

  const grid_shape& shape() const { return g_; }
  T h() const { return h_; }
  T dt() const { return dt_; }

  // max |D.u| over the lattice.
  double max_divergence() {
    divergence(T(1));
    double m = 0;
    for_nodes([&](index_t q) { m = std::max(m, double(std::abs(rhs_.v[q]))); });
    return m;
  }
  // Kinetic energy 1/2 rho sum |u|^2 h^3 and max |u|.
  void energy(double& ke, double& umax) const {
    double s = 0, m = 0;
    for_nodes([&](index_t q) {
      const double v2 = double(u.c[0][q]) * u.c[0][q] + double(u.c[1][q]) * u.c[1][q] +
                        double(u.c[2][q]) * u.c[2][q];
      s += v2, m = std::max(m, v2);
    });
    ke = 0.5 * cfg_.rho * s * double(h_) * h_ * h_;
    umax = std::sqrt(m);
  }
  template <class F>
  void for_nodes(F&& fn) const {
    for (int k = 0; k < g_.n; ++k)
      for (int j = 0; j < g_.n; ++j)
        for (int i = 0; i < g_.n; ++i) fn(g_.at(i, j, k));
  }
  const scalar_field<T>& pressure() const { return p_; }

  vec_field<T> u;
  std::vector<fiber_group<T>> groups;
  marker_set<T> mk;

 private:
  template <class F>
  void for_points(F&& fn) {  // fn(group, its element q, the point's marker slot)
    for (auto& fg : groups)
      for (int k = 0; k < fg.X.np; ++k)
        for (int l = 0; l < fg.X.nf; ++l)
          fn(fg, fg.X.view().at(k, l), slot_[fg.offset + k * fg.X.nf + l]);
  }
  // Markers sorted by lattice row (plane K, then row J), a counting sort: the paper's sort by
  // plane index, and neighbours in the marker list are neighbours on the lattice. Points move
  // less than h in a few steps: the order is renewed every 8 steps (and it only decides the
  // order of the additions in spreading).
  void load_markers() {
    if (steps_++ % 8 == 0) sort_markers();
    for_points([&](fiber_group<T>& fg, index_t q, int m) {
      mk.x[m] = fg.X.x[q], mk.y[m] = fg.X.y[q], mk.z[m] = fg.X.z[q];
      mk.plane[m] = ref::plane_index(mk.z[m], h_, g_.n);
    });
  }
  void sort_markers() {
    const int n = g_.n;
    bin_.assign(size_t(n) * n + 1, 0);
    int p = 0;
    for (auto& fg : groups)
      for (int k = 0; k < fg.X.np; ++k)
        for (int l = 0; l < fg.X.nf; ++l, ++p) {
          const index_t q = fg.X.view().at(k, l);
          key_[p] = ref::plane_index(fg.X.z[q], h_, n) * n + ref::plane_index(fg.X.y[q], h_, n);
          ++bin_[key_[p] + 1];
        }
    for (size_t b = 1; b < bin_.size(); ++b) bin_[b] += bin_[b - 1];
    for (int i = 0; i < p; ++i) slot_[i] = bin_[key_[i]]++;
  }
  void interpolate() {
    for (auto& a : mk.u) std::fill(a.begin(), a.end(), T(0));
    T* U[3] = {mk.u[0].data(), mk.u[1].data(), mk.u[2].data()};
    if (cfg_.simd)
      simd::interp(cfg_.kernel, view(std::as_const(u)), h_, mk.points(), U);
    else
      ref::interp(cfg_.kernel, view(std::as_const(u)), h_, mk.points(), U);
  }
  void predict() {
    for_points([&](fiber_group<T>& fg, index_t q, int m) {
      fg.X0.x[q] = fg.X.x[q] + dt_ * mk.u[0][m];
      fg.X0.y[q] = fg.X.y[q] + dt_ * mk.u[1][m];
      fg.X0.z[q] = fg.X.z[q] + dt_ * mk.u[2][m];
    });
    for (auto& fg : groups) fg.X0.fill_padding();
  }
  int implicit_forces() {
    int worst = 0;
    for (auto& fg : groups) {
      // (46) with dq for da (a layer, Eq. 11), times dt^2 as in (55)
      const double c = 3.0 / (8.0 * h_);
      const double lam = cfg_.dt * cfg_.dt * cfg_.beta * fg.dq * fg.ds * c * c * c / cfg_.rho;
      const double tol = cfg_.newton_tol > 0 ? cfg_.newton_tol : (sizeof(T) == 8 ? 1e-10 : 1e-4);
      const newton_params<T> prm{T(lam), T(tol * h_), cfg_.newton_max_iter};
      const int it =
          cfg_.simd ? simd::implicit_force(fg.law, fg.ds, prm, fg.X0.cview(), fg.f.view(), fg.swork)
                    : ref::implicit_force(fg.law, fg.ds, prm, fg.X0.cview(), fg.f.view(), fg.work);
      if (it < 0) return -1;
      worst = std::max(worst, it);
    }
    for_points([&](fiber_group<T>& fg, index_t q, int m) {
      const T w = fg.dq * fg.ds;
      mk.f[0][m] = w * fg.f.x[q], mk.f[1][m] = w * fg.f.y[q], mk.f[2][m] = w * fg.f.z[q];
    });
    return worst;
  }
  void save_un() {
    for (int s = 0; s < 3; ++s) std::copy(u.c[s].begin(), u.c[s].end(), un_.c[s].begin());
  }
  void spread_forces() {
    const T* f[3] = {mk.f[0].data(), mk.f[1].data(), mk.f[2].data()};
    const T scale = T(cfg_.dt / cfg_.rho);
    if (cfg_.simd)
      simd::spread(cfg_.kernel, mk.points(), f, h_, scale, view(u));
    else
      ref::spread(cfg_.kernel, mk.points(), f, h_, scale, view(u));
  }
  void sweep(int s) {
    const adi_coeffs<T> cf{T(cfg_.mu * cfg_.dt / (cfg_.rho * double(h_) * h_)), dt_ / (T(2) * h_)};
    if (cfg_.simd)
      simd::adi_sweep(s, cf, un_[s], view(u), line_.data());
    else
      ref::adi_sweep(s, cf, un_[s], view(u), line_.data());
  }
  void project(timer& t) {
    divergence(T(cfg_.rho / cfg_.dt));
    t.lap(ph_project);
    poisson_.forward(rhs_.data(), 0, g_.n);  // (53): D.G p = (rho/dt) D.u***
    t.lap(ph_fft);
    poisson_.zsolve(0, g_.n);
    t.lap(ph_zsolve);
    poisson_.inverse(p_.data(), 0, g_.n);
    t.lap(ph_fft);
    const T scale = T(cfg_.dt / cfg_.rho);
    if (cfg_.simd)
      simd::grad_correct(p_.data(), h_, scale, view(u));
    else
      ref::grad_correct(p_.data(), h_, scale, view(u));
    t.lap(ph_project);
  }
  void divergence(T scale) {  // rhs = scale D.u
    if (cfg_.simd)
      simd::divergence(view(std::as_const(u)), h_, scale, rhs_.data());
    else
      ref::divergence(view(std::as_const(u)), h_, scale, rhs_.data());
  }
  void advance() {
    for_points([&](fiber_group<T>& fg, index_t q, int m) {
      fg.X.x[q] += dt_ * mk.u[0][m], fg.X.y[q] += dt_ * mk.u[1][m], fg.X.z[q] += dt_ * mk.u[2][m];
    });
    for (auto& fg : groups) fg.X.fill_padding();
  }

  vec_field<T> un_;
  std::vector<int> key_, slot_, bin_;  // marker sort: key and slot of each point, bin starts
  long steps_ = 0;
  scalar_field<T> rhs_, p_;
  fourier_toeplitz<T> poisson_;
  aligned_vector<T> line_;
};

}  // namespace ff
