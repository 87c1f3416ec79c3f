// The immersed-boundary time step of Peskin & McQueen (1989), Eqs. (44)-(54), on OpenMP threads.
// Every phase is one parallel region over independent instances (points, fiber lanes, planes,
// lines, Fourier rows); spreading runs by plane owners. Shares are taken of the team actually
// running (at most the configured threads, whose scratch is allocated). The result is bitwise the
// same for any thread count: no phase's arithmetic depends on how its instances are split.
#pragma once
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "kernels/adi.hpp"
#include "kernels/interp.hpp"
#include "kernels/newton.hpp"
#include "kernels/fourier_toeplitz.hpp"
#include "kernels/spread.hpp"
#include "kernels/stencil.hpp"
#include "solver/scene/setup.hpp"
#include "solver/step/fiber_markers.hpp"
#include "solver/step/phases.hpp"
#include "solver/step/scatter.hpp"

namespace ff {

template <class T>
class ib_solver {
  step_config cfg_;  // declared first: the fields below are built from g_
  T h_, dt_;
  grid_shape g_;
  int nt_;  // threads

 public:
  ib_solver(const step_config& cfg, const std::vector<group_init>& init)
      : cfg_(cfg),
        h_(T(1) / cfg.n),
        dt_(T(cfg.dt)),
        g_(make_shape<T>(cfg.n)),
        nt_(cfg.threads > 0 ? cfg.threads : omp_get_max_threads()),
        u(g_),
        fm_(cfg.n, nt_, cfg.simd, init),
        mk(fm_.mk),
        un_(g_),
        rhs_(g_),
        p_(g_),
        poisson_(g_, h_, cfg.simd, nt_) {
    for (int t = 0; t < nt_; ++t) line_.emplace_back(adi_scratch_size<T>(cfg.n));
    const int lanes = cfg.simd ? simd::width<T> : 1;  // Newton's work items
    for (size_t g = 0; g < fm_.groups.size(); ++g)
      for (int l = 0; l < fm_.groups[g].X.nf; l += lanes) items_.push_back({int(g), l});
    planes_.resize(g_.n);
  }

  // One step (44)-(54). Returns the Newton iterations (max over fibers), -1 if Newton failed.
  int step() {
    timer t{phase_seconds};
    fm_.sort(h_);  // X^n, plane indices, the sort by plane
    t.lap(ph_update);
    interpolate();  // (45): U^n = sum u^n delta_h(x - X^n) h^3
    t.lap(ph_interp);
    predict();                          // X0 = X^n + dt U^n
    const int its = implicit_forces();  // (44)-(47), (55): f* by Newton
    t.lap(ph_newton);
    if (its < 0) return its;
    if (!un_valid_) save_un();  // u^n convects the sweeps (else kept by the last projection)
    t.lap(ph_adi_x);
    spread_forces();  // (48)-(49): u = u^n + dt/rho F*, by plane owners
    t.lap(ph_spread);
    for (int s = 0; s < 3; ++s) sweep(s), t.lap(ph_adi_x + s);  // (50)
    project(t);                                                 // (51)-(53)
    interpolate();                                              // (54): U = interp(u^{n+1}, X^n)
    t.lap(ph_interp);
    fm_.advance(dt_);  // X^{n+1} = X^n + dt U
    t.lap(ph_update);
    return its;
  }

  // Seconds spent in each phase since construction (or the last reset).
  std::array<double, ph_count> phase_seconds{};

  const grid_shape& shape() const { return g_; }
  T h() const { return h_; }
  T dt() const { return dt_; }
  int threads() const { return nt_; }

  // max |D.u| over the lattice.
  double max_divergence() {
    divergence(T(1));
    return over_nodes([&](index_t q) { return double(std::abs(rhs_.v[q])); }).max;
  }
  // Kinetic energy 1/2 rho sum |u|^2 h^3 and max |u|.
  void energy(double& ke, double& umax) {
    const sum_max s = over_nodes([&](index_t q) {
      return double(u.c[0][q]) * u.c[0][q] + double(u.c[1][q]) * u.c[1][q] +
             double(u.c[2][q]) * u.c[2][q];
    });
    ke = 0.5 * cfg_.rho * s.sum * double(h_) * h_ * h_;
    umax = std::sqrt(s.max);
  }
  const scalar_field<T>& pressure() const { return p_; }

  // The fiber groups, their positions X^n brought up to date from the markers.
  const std::vector<fiber_group<T>>& fibers() { return fm_.fibers(); }

  // The whole state between steps (u^n and the markers'), saved and restored bit for bit.
  struct state {
    std::vector<T> u[3];  // the padded lattice arrays
    marker_state<T> markers;
  };
  void save_state(state& s) const {
    for (int c = 0; c < 3; ++c) s.u[c].assign(u.c[c].begin(), u.c[c].end());
    fm_.save(s.markers);
  }
  void restore_state(const state& s) {
    for (int c = 0; c < 3; ++c) std::copy(s.u[c].begin(), s.u[c].end(), u.c[c].begin());
    fm_.restore(s.markers);
    un_valid_ = false;
  }
  size_t marker_f_size() const { return fm_.f_size(); }
  int points() const { return fm_.points(); }

  // The velocity. Set it before the first step, or call velocity_changed() after setting it.
  vec_field<T> u;
  void velocity_changed() { un_valid_ = false; }

 private:
  fiber_markers<T> fm_;
  marker_set<T>& mk;  // fm_'s markers
  struct sum_max {
    double sum = 0, max = 0;
  };
  // Sum and max of value(q) >= 0 over every node: per plane in parallel, then plane by plane
  // in order (the same result for any thread count).
  template <class F>
  sum_max over_nodes(F&& value) {
#pragma omp parallel for schedule(static) num_threads(nt_)
    for (int k = 0; k < g_.n; ++k) {
      sum_max a;
      for (int j = 0; j < g_.n; ++j)
        for (int i = 0; i < g_.n; ++i) {
          const double v = value(g_.at(i, j, k));
          a.sum += v, a.max = std::max(a.max, v);
        }
      planes_[k] = a;
    }
    sum_max r;
    for (const sum_max& a : planes_) r.sum += a.sum, r.max = std::max(r.max, a.max);
    return r;
  }
  void interpolate() {  // each thread its share of the batches of 64
    const int nb = mk.padded / batch_size;
#pragma omp parallel num_threads(nt_)
    {
      const auto [b0, b1] = share(nb, omp_get_thread_num(), omp_get_num_threads());
      const int m0 = b0 * batch_size, count = (b1 - b0) * batch_size;
      T* U[3] = {mk.u[0].data() + m0, mk.u[1].data() + m0, mk.u[2].data() + m0};
      for (T* c : U) std::fill(c, c + count, T(0));
      if (cfg_.simd)
        simd::interp(cfg_.kernel, view(std::as_const(u)), h_, fm_.markers(m0, count), U);
      else
        ref::interp(cfg_.kernel, view(std::as_const(u)), h_, fm_.markers(m0, count), U);
    }
  }
  void predict() {
    fm_.for_points([&](fiber_group<T>& fg, index_t q, int m) {
      fg.X0.x[q] = mk.x[m] + dt_ * mk.u[0][m];
      fg.X0.y[q] = mk.y[m] + dt_ * mk.u[1][m];
      fg.X0.z[q] = mk.z[m] + dt_ * mk.u[2][m];
    });
    for (auto& fg : fm_.groups) fg.X0.fill_padding();
  }
  newton_params<T> params(const fiber_group<T>& fg) const {
    // (46) with dq for da (a layer, Eq. 11), times dt^2 as in (55)
    const double c = 3.0 / (8.0 * h_);
    const double lam = cfg_.dt * cfg_.dt * cfg_.beta * fg.dq * fg.ds * c * c * c / cfg_.rho;
    const double tol = cfg_.newton_tol > 0 ? cfg_.newton_tol : (sizeof(T) == 8 ? 1e-10 : 1e-4);
    return {T(lam), T(tol * h_), cfg_.newton_max_iter, cfg_.newton_fixed_point, true};
  }
  // Newton on the work items (a lane batch of a group, or one fiber with ref::) in parallel.
  int implicit_forces() {
    int worst = 0, failed = 0;
    const int ni = int(items_.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(nt_) reduction(max : worst, failed)
    for (int i = 0; i < ni; ++i) {
      auto& fg = fm_.groups[items_[i].group];
      const int t = omp_get_thread_num(), l = items_[i].lane;
      const int it = cfg_.simd ? simd::newton_lanes(fg.law, fg.ds, params(fg), fg.X0.cview(),
                                                    fg.f.view(), l, fg.swork[t])
                               : ref::newton_fiber(fg.law, fg.ds, params(fg), fg.X0.cview(),
                                                   fg.f.view(), l, fg.work[t]);
      worst = std::max(worst, it), failed = std::max(failed, int(it < 0));
    }
    if (failed) return -1;
    fm_.for_markers([&](fiber_group<T>& fg, index_t q, int m) {
      const T w = fg.dq * fg.ds;
      mk.f[0][m] = w * fg.f.x[q], mk.f[1][m] = w * fg.f.y[q], mk.f[2][m] = w * fg.f.z[q];
    });
    return worst;
  }
  // u^n, the sweeps' convection coefficients, before the forces are added.
  void save_un() {
    const index_t size = g_.size();
#pragma omp parallel num_threads(nt_)
    {
      const auto [q0, q1] = share(size, omp_get_thread_num(), omp_get_num_threads());
      for (int s = 0; s < 3; ++s) std::copy(u.c[s].begin() + q0, u.c[s].begin() + q1, un_[s] + q0);
    }
  }
  // Each thread spreads into its planes, cut where the markers that reach them balance.
  void spread_forces() {
    const T scale = T(cfg_.dt / cfg_.rho);
    const T* f[3] = {mk.f[0].data(), mk.f[1].data(), mk.f[2].data()};
#pragma omp parallel num_threads(nt_)
    {
#pragma omp single
      plane_owners(fm_.sorted, omp_get_num_threads(), owners_);
      const int t = omp_get_thread_num();
      spread_planes(cfg_.simd, cfg_.kernel, fm_.markers(0, fm_.points()), f, fm_.sorted, owners_[t],
                    owners_[t + 1], 0, g_.n, h_, scale, view(u));
    }
  }
  // (50) along axis s: each thread its share of the planes (x, y) or rows (z), own scratch.
  void sweep(int s) {
    const adi_coeffs<T> cf{T(cfg_.mu * cfg_.dt / (cfg_.rho * double(h_) * h_)), dt_ / (T(2) * h_)};
#pragma omp parallel num_threads(nt_)
    {
      const int t = omp_get_thread_num();
      const auto [o0, o1] = share(g_.n, t, omp_get_num_threads());
      if (cfg_.simd)
        simd::adi_sweep(s, cf, un_[s], view(u), line_[t].data(), o0, o1);
      else
        ref::adi_sweep(s, cf, un_[s], view(u), line_[t].data(), o0, o1);
    }
  }
  // fn(t, first, end) on each thread's share of the n planes (or spectrum rows).
  template <class F>
  void by_planes(F&& fn) {
#pragma omp parallel num_threads(nt_)
    {
      const int t = omp_get_thread_num();
      const auto [k0, k1] = share(g_.n, t, omp_get_num_threads());
      fn(t, k0, k1);
    }
  }
  void project(timer& t) {
    divergence(T(cfg_.rho / cfg_.dt));
    t.lap(ph_project);
    by_planes([&](int, int k0, int k1) { poisson_.forward(rhs_.data(), k0, k1); });  // (53)
    t.lap(ph_fft);
    by_planes([&](int th, int k0, int k1) { poisson_.zsolve(k0, k1, th); });
    t.lap(ph_zsolve);
    by_planes([&](int, int k0, int k1) { poisson_.inverse(p_.data(), k0, k1); });
    t.lap(ph_fft);
    const T scale = T(cfg_.dt / cfg_.rho);
    by_planes([&](int, int k0, int k1) {  // (51)-(52), then u^{n+1} kept while in cache
      for (int k = k0; k < k1; ++k) {
        if (cfg_.simd)
          simd::grad_correct(p_.data(), h_, scale, view(u), k, k + 1);
        else
          ref::grad_correct(p_.data(), h_, scale, view(u), k, k + 1);
        for (int c = 0; c < 3; ++c)
          std::copy(u[c] + k * g_.sz, u[c] + (k + 1) * g_.sz, un_[c] + k * g_.sz);
      }
    });
    un_valid_ = true;  // the next step's u^n
    t.lap(ph_project);
  }
  void divergence(T scale) {  // rhs = scale D.u
    by_planes([&](int, int k0, int k1) {
      if (cfg_.simd)
        simd::divergence(view(std::as_const(u)), h_, scale, rhs_.data(), k0, k1);
      else
        ref::divergence(view(std::as_const(u)), h_, scale, rhs_.data(), k0, k1);
    });
  }
  struct work_item {
    int group, lane;  // a group's lane batch (simd) or fiber (ref) for Newton
  };
  vec_field<T> un_;
  scalar_field<T> rhs_, p_;
  fourier_toeplitz<T> poisson_;
  bool un_valid_ = false;                // un_ holds u (saved by the last projection)
  std::vector<int> owners_;              // the spreading threads' planes
  std::vector<work_item> items_;         // Newton's
  std::vector<aligned_vector<T>> line_;  // ADI scratch, one per thread
  std::vector<sum_max> planes_;          // per-plane partial reductions
};

}  // namespace ff
