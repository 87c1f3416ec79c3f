// The step as phases, one after another, each a parallel region over independent instances of
// the whole lattice (planes, lines, Fourier rows; points for the interaction): (44)-(54) in the
// paper's order. The same arithmetic as the streamed schedule, bit for bit.
#pragma once
#include <omp.h>

#include <algorithm>
#include <array>
#include <memory>
#include <vector>

#include "kernels/adi.hpp"
#include "kernels/fourier_toeplitz.hpp"
#include "kernels/stencil.hpp"
#include "kernels/vector_potential.hpp"
#include "solver/dist/slab_zlines.hpp"
#include "solver/step/fibers.hpp"
#include "solver/step/implicit.hpp"

namespace ff {

template <class T>
class phases_step {
 public:
  phases_step(const step_config& cfg, int threads)
      : cfg_(cfg),
        h_(T(1) / cfg.n),
        dt_(T(cfg.dt)),
        g_(shape_of(cfg)),
        nt_(threads),
        u(g_),
        un_(g_),
        rhs_(g_),
        p_(g_),
        poisson_(g_, h_, cfg.simd, nt_, -1, slab_of(cfg).first, slab_of(cfg).second),
        a_(fib_curl(cfg) ? g_ : grid_shape{}),
        mp_(cfg.mpi && cfg.mpi->size() > 1 ? cfg.mpi : nullptr),
        lo_(mp_ ? mp_->k0() : 0),
        hi_(mp_ ? mp_->k1() : g_.n) {
    if (fib_curl(cfg))
      vp_ = std::make_unique<vector_potential<T>>(g_, cfg.simd, nt_, slab_of(cfg).first,
                                                  slab_of(cfg).second);
    for (int t = 0; t < nt_; ++t) line_.emplace_back(adi_scratch_size<T>(cfg.n));
    if (mp_ && mp_->single_threaded() && nt_ > 1)
      throw input_error(
          "MPI gives no thread support here (MPI_THREAD_FUNNELED): run with --threads 1");
    if (mp_)
      zl_ = std::make_unique<slab_zlines<T>>(*mp_, g_, cfg.simd, nt_, rhs_.data(), p_.data());
    // Under MPI the Poisson spectrum (this rank's planes, its rows) lives in u^n's arrays,
    // which are free from the z-sweep to the end of the projection (which refills them); not
    // with the implicit coupling, whose products are convected by u^n after the projection.
    if (mp_ && cfg.coupling != coupling_kind::implicit)
      poisson_.lend(un_[0], un_[1], std::size_t(g_.size()));
    if (cfg.coupling == coupling_kind::implicit)
      im_ = std::make_unique<implicit_coupling<T>>(cfg.implicit, g_, dt_, nt_);
  }

  // One step (44)-(54). Returns the Newton iterations (max over fibers), -1 if Newton failed,
  // -2 if the implicit coupling's Krylov solve did not converge.
  int step(ib_fibers<T>& fib, timer& t) {
    double c0 = markers_seconds();
    fib.route();  // X^n by plane, sorted (under MPI: to the plane owners)
    t.lap(ph_update), t.shift(ph_update, ph_comm, markers_seconds() - c0);
    interpolate(fib, t);  // (45): U^n = sum u^n delta_h(x - X^n) h^3
    fib.predict();        // X0 = X^n + dt U^n
    c0 = markers_seconds();
    const int its = fib.implicit_forces();  // (44)-(47), (55): f* by Newton (MPI: to the markers)
    t.lap(ph_newton), t.shift(ph_newton, ph_comm, markers_seconds() - c0);
    if (its < 0) return its;
    if (im_) fib.coupling_point(), t.lap(ph_krylov);  // implicit: and the last correction's
    if (!un_valid_) save_un();  // u^n convects the sweeps (else kept by the last projection)
    t.lap(ph_adi_x);
    spread_forces(fib, u);  // (48)-(49): u = u^n + dt/rho F*, by plane owners
    t.lap(ph_spread);
    sweep(0, u), t.lap(ph_adi_x), sweep(1, u), t.lap(ph_adi_y);  // (50), each rank its planes
    zsweep(u, t);
    project(t, u, p_, !im_);  // (51)-(53)
    interpolate(fib, t);      // (54): U = interp(u^{n+1}, X^n)
    if (im_) {                // U, u^{n+1}, p with F at X^{n+1} (implicit.hpp)
      const auto respond = [&](vec_field<T>& v, scalar_field<T>& q) {
        response(fib, v, q, t), interpolate_response(fib, v, t);
      };
      if (im_->solve(fib, u, p_, un_, respond, t) < 0) return -2;
      un_valid_ = true;                             // the solve left un_ = u
      if (im_->iterations() > 0) a_valid_ = false;  // u changed (and a_ held the products')
    }
    if (fib.curl() && !mp_) keep_xn(fib);  // for the fluid's pressure (physical_pressure)
    fib.markers().advance(dt_);            // X^{n+1} = X^n + dt U (MPI: the owners')
    t.lap(ph_update);
    p_physical_ = !fib.curl();
    if (mp_ && fib.curl()) physical_pressure(fib);  // collective: made now, not on a read
    return its;
  }

  // The fluid's pressure. The divergence-free pair's lattice force M g is divergence-free, so
  // the solve's p holds none of the fibers' load. That part is phi, L phi = D.(S f): S the
  // paper's spreading (delta_h) of the step's forces at X^n, L = D.G the projection's operator,
  // phi the potential of the gradient part of S f that the pair leaves out. The fluid's pressure
  // is p + phi, made once a step when an output first reads it (the state is untouched;
  // under MPI at the end of the step, the markers of a rank's planes still at X^n).
  const scalar_field<T>& physical_pressure(ib_fibers<T>& fib) {
    if (p_physical_) return p_;
    marker_set<T>& mk = fib.lattice();
    for (int c = 0; c < 3; ++c) total_f_[c].assign(mk.f[c].begin(), mk.f[c].end());
    if (im_) {  // the force at the solution: F* + the guess's + dq ds K(Z0) d
      const std::vector<T>& d = im_->correction();
      const std::size_t n = d.size() / 3, nm = mk.f[0].size();  // (MPI: every lattice marker's)
      wkd_.resize(3 * nm);  // kept: under MPI this runs every step
      const T* z[3] = {d.data(), d.data() + n, d.data() + 2 * n};
      T* out[3] = {wkd_.data(), wkd_.data() + nm, wkd_.data() + 2 * nm};
      fib.coupling_jacobian(z, out);
      for (int c = 0; c < 3; ++c)
        for (std::size_t m = 0; m < std::size_t(mk.count); ++m) total_f_[c][m] += out[c][m];
    }
    swap_xf(mk);  // X^n and the force in the markers, X^{n+1} and mk.f kept aside
    spread_by_owners(fib, a_, T(1), true, true);
    swap_xf(mk);
    a_valid_ = false;
    if (mp_) a_ghosts(1, 1);
    divergence(T(1), a_);  // rhs_ = D.(S f), then phi into rhs_
    solve_poisson(rhs_.data(), nullptr);
    if (mp_ && !im_) un_valid_ = false;  // the spectrum lives in u^n's arrays (copied again)
    by_planes([&](int, int k0, int k1) {
      for (index_t q = g_.slot(k0); q < g_.slot(k0) + (k1 - k0) * g_.sz; ++q) p_.v[q] += rhs_.v[q];
    });
    if (mp_) {  // p's ghost planes, as the projection leaves them (the frames' pieces read them)
      T* pf[1] = {p_.data()};
      mp_->ghosts(g_, pf, 1, 1, 1);
    }
    p_physical_ = true;
    return p_;
  }

  // Per plane k: the sum and max of value(q) >= 0 over its nodes (in node order); each rank
  // its planes, then every plane's to every rank.
  template <class F>
  void over_planes(std::vector<double>& sum, std::vector<double>& max, F&& value) {
    sum.assign(g_.n, 0), max.assign(g_.n, 0);
#pragma omp parallel for schedule(static) num_threads(nt_)
    for (int k = lo_; k < hi_; ++k) {
      double s = 0, m = 0;
      for (int j = 0; j < g_.n; ++j)
        for (int i = 0; i < g_.n; ++i) {
          const double v = value(g_.at(i, j, k));
          s += v, m = std::max(m, v);
        }
      sum[k] = s, max[k] = m;
    }
    if (mp_) mp_->gather_plane_values(sum), mp_->gather_plane_values(max);
  }
  // Per plane: sum |u|^2 and its max, max |D.u|.
  void energy_planes(std::vector<double>& sum, std::vector<double>& max) {
    over_planes(sum, max, [&](index_t q) {
      return double(u.c[0][q]) * u.c[0][q] + double(u.c[1][q]) * u.c[1][q] +
             double(u.c[2][q]) * u.c[2][q];
    });
  }
  void divergence_planes(std::vector<double>& sum, std::vector<double>& max) {
    if (mp_ && !ghosts_ok_) ghost(1, 2, 3);
    divergence(T(1), u);
    over_planes(sum, max, [&](index_t q) { return double(std::abs(rhs_.v[q])); });
  }

  const grid_shape& shape() const { return g_; }
  const scalar_field<T>& pressure() const { return p_; }
  void velocity_changed() { un_valid_ = a_valid_ = ghosts_ok_ = false; }
  // The pressure's and the Poisson step's bytes besides the arrays of u.
  std::size_t spectrum_bytes() const { return poisson_.bytes(); }
  slabs* mpi() const { return mp_; }
  // Under MPI: u's ghost planes current (a collective call; p's are, after a projection).
  void refresh_ghosts() {
    if (mp_ && !ghosts_ok_) ghost(1, 2, 3);
  }
  const implicit_coupling<T>* coupling() const { return im_.get(); }
  implicit_coupling<T>* coupling() { return im_.get(); }

 private:
  void keep_xn(ib_fibers<T>& fib) {  // X^n of the lattice's markers, before the update
    const marker_set<T>& mk = fib.mk;
    xn_[0].assign(mk.x.begin(), mk.x.end()), xn_[1].assign(mk.y.begin(), mk.y.end());
    xn_[2].assign(mk.z.begin(), mk.z.end());
  }
  void swap_xf(marker_set<T>& mk) {  // the markers' X and f <-> X^n and the total force
    if (!mp_) std::swap(mk.x, xn_[0]), std::swap(mk.y, xn_[1]), std::swap(mk.z, xn_[2]);
    for (int c = 0; c < 3; ++c) std::swap(mk.f[c], total_f_[c]);
  }
  // u^n, the sweeps' convection coefficients, before the forces are added.
  void save_un() {
    const index_t size = (hi_ - lo_) * g_.sz;
#pragma omp parallel num_threads(nt_)
    {
      auto [q0, q1] = share(size, omp_get_thread_num(), omp_get_num_threads());
      q0 += g_.slot(lo_), q1 += g_.slot(lo_);
      for (int s = 0; s < 3; ++s) std::copy(u.c[s].begin() + q0, u.c[s].begin() + q1, un_[s] + q0);
    }
  }
  double markers_seconds() const { return mp_ ? mp_->seconds[comm_markers] : 0; }
  static bool fib_curl(const step_config& c) { return c.interaction == interaction_kind::divfree; }
  // Under MPI this rank's planes (and Poisson rows) [k0, k1); one process: {0, -1}.
  static std::pair<int, int> slab_of(const step_config& c) {
    if (!c.mpi || c.mpi->size() < 2) return {0, -1};
    return {c.mpi->k0(), c.mpi->k1()};
  }
  // The arrays' shape: the whole lattice, or under MPI this rank's slab with the ghost planes
  // the kernels read (interpolation: 1 below, 2 above; D.u and G p: 1 each side).
  static grid_shape shape_of(const step_config& c) {
    const auto [k0, k1] = slab_of(c);
    const grid_shape g = make_shape<T>(c.n);
    return k1 < 0 ? g : slab_shape(g, k0, k1, slabs::ghosts_below, slabs::ghosts_above);
  }
  // U at the markers: (41), or the divergence-free pair from the potential of u (kept until u
  // changes: the step's (54) serves the next step's (45)).
  void interpolate(ib_fibers<T>& fib, timer& t) {
    if (fib.curl() && !a_valid_) potential(), t.lap(ph_potential);
    if (mp_ && !ghosts_ok_ && !fib.curl()) ghost(1, 2, 3), t.lap(ph_comm);
    const double c0 = markers_seconds();
    if (fib.curl())
      fib.interpolate_lattice(view(std::as_const(a_)), mean_);  // a_'s ghosts: potential_of
    else
      fib.interpolate_lattice(view(std::as_const(u)));  // under MPI: U to the points' owners
    t.lap(ph_interp), t.shift(ph_interp, ph_comm, markers_seconds() - c0);
  }
  // Ghost planes of the first nf components of u: below, above.
  void ghost(int below, int above, int nf) {
    T* f[3] = {u[0], u[1], u[2]};
    if (nf == 1) f[0] = u[2];
    mp_->ghosts(g_, f, nf, below, above);
    ghosts_ok_ = nf == 3 && below >= 1 && above >= 2;
  }
  // (50) along z. Under MPI the z-lines cross the slabs: the pipelined recurrence
  // (slab_zlines.hpp), then w's ghost planes for D.u.
  // factors: arrays free for the pipeline's factors (else the divergence's and the pressure's).
  void zsweep(vec_field<T>& w, timer& t, T* factors = nullptr) {
    if (!mp_) return sweep(2, w), t.lap(ph_adi_z);
    const adi_coeffs<T> cf = coeffs();
    T* d[3] = {w[0], w[1], w[2]};
    zl_->sweep(cf, un_[2], d, factors ? rhs_.data() : nullptr, factors);
    t.lap(ph_adi_z);
    T* f[1] = {w[2]};
    mp_->ghosts(g_, f, 1, 1, 1), t.lap(ph_comm);  // w's ghost planes for D.w
    if (&w == &u) ghosts_ok_ = false;
  }
  adi_coeffs<T> coeffs() const {
    return {T(cfg_.mu * cfg_.dt / (cfg_.rho * double(h_) * h_)),
            cfg_.convection ? dt_ / (T(2) * h_) : T(0)};
  }
  // A = M u (kernels/vector_potential.hpp), and u's mean.
  void potential() { potential_of(view(std::as_const(u)), mean_), a_valid_ = true; }
  // a_ = M v, and v's mean from the planes' sums (their transforms' (0, 0) coefficients) in
  // plane order.
  void potential_of(const vec_view<const T>& v, T mean[3]) {
    apply_m(v, view(a_), mean);
    if (mp_) a_ghosts(1, 2);  // for the interpolation
  }
  void a_ghosts(int below, int above) {
    T* f[3] = {a_[0], a_[1], a_[2]};
    mp_->ghosts(g_, f, 3, below, above);
  }
  // The implicit coupling's products: the markers' U = J v from a response v, by the step's
  // interaction (divfree: from v's potential, in a_, which then holds no longer u's).
  void interpolate_response(ib_fibers<T>& fib, vec_field<T>& v, timer& t) {
    if (fib.curl()) {
      T mean[3];
      potential_of(view(std::as_const(v)), mean), a_valid_ = false, t.lap(ph_potential);
      fib.interpolate_lattice(view(std::as_const(a_)), mean, false);
    } else {
      if (mp_) {  // the interpolation's ghost planes
        T* f[3] = {v[0], v[1], v[2]};
        mp_->ghosts(g_, f, 3, 1, 2), t.lap(ph_comm);
      }
      fib.interpolate_lattice(view(std::as_const(v)), nullptr, false);
    }
    t.lap(ph_interp);
  }
  // out = M in (and mean: in's mean); add given: out += M in + add at the nodes.
  void apply_m(const vec_view<const T>& in, const vec_view<T>& out, T* mean = nullptr,
               const T* add = nullptr) {
    by_planes([&](int, int k0, int k1) { vp_->forward(in, k0, k1); });
    for (int c = 0; mp_ && c < 3; ++c) mp_->transpose_spectrum(vp_->planes(c), vp_->rows(c), true);
    for (int c = 0; mean && c < 3; ++c) {  // the planes' sums, in plane order
      plane_values_.assign(g_.n, 0.0);
      for (int k = lo_; k < hi_; ++k) plane_values_[k] = vp_->plane_sum(c, k);
      if (mp_) mp_->gather_plane_values(plane_values_);
      double sm = 0;
      for (int k = 0; k < g_.n; ++k) sm += plane_values_[k];
      mean[c] = T(sm / (double(g_.n) * g_.n * g_.n));
    }
    by_planes([&](int t, int k0, int k1) { vp_->columns(k0, k1, t); });  // (MPI: its rows)
    for (int c = 0; mp_ && c < 3; ++c) mp_->transpose_spectrum(vp_->planes(c), vp_->rows(c), false);
    by_planes([&](int t, int k0, int k1) { vp_->inverse(out, k0, k1, t, add); });
  }
  // The markers' forces times scale added into `into` (zeroed first if zero): each thread its
  // planes, cut where the markers that reach them balance (paper: by delta_h even with the
  // divergence-free pair, whose own spreading is g).
  void spread_by_owners(ib_fibers<T>& fib, vec_field<T>& into, T scale, bool zero,
                        bool paper = false) {
    if (zero)
      by_planes([&](int, int k0, int k1) {
        for (int s = 0; s < 3; ++s)
          std::fill(into[s] + g_.slot(k0), into[s] + g_.slot(k0) + (k1 - k0) * g_.sz, T(0));
      });
#pragma omp parallel num_threads(nt_)
    {
#pragma omp single
      plane_owners(fib.lattice_sort(), omp_get_num_threads(), owners_, lo_, hi_);
      const int t = omp_get_thread_num();
      fib.spread(view(into), scale, owners_[t], owners_[t + 1], 0, g_.n, paper);
    }
  }
  // (48)-(49): w += dt/rho F*. The divergence-free pair spreads g into a_, then w += dt/rho
  // (M g + sum f), the sum added as M's inverse transforms leave each plane.
  void spread_forces(ib_fibers<T>& fib, vec_field<T>& w) {
    const T scale = T(cfg_.dt / cfg_.rho);
    if (!fib.curl()) return spread_by_owners(fib, w, scale, false);
    spread_by_owners(fib, a_, scale, true);
    a_valid_ = false;
    T fs[3];
    force_sum(fib, fs);
    for (T& f : fs) f *= scale;
    apply_m(view(std::as_const(a_)), view(w), nullptr, fs);
  }
  // (50) along axis s: each thread its share of the planes (x, y) or rows (z), own scratch.
  void sweep(int s, vec_field<T>& w) {
    const adi_coeffs<T> cf = coeffs();
#pragma omp parallel num_threads(nt_)
    {
      const int t = omp_get_thread_num();
      auto [o0, o1] = share(hi_ - lo_, t, omp_get_num_threads());
      o0 += lo_, o1 += lo_;
      if (cfg_.simd)
        simd::adi_sweep(s, cf, un_[s], view(w), line_[t].data(), o0, o1);
      else
        ref::adi_sweep(s, cf, un_[s], view(w), line_[t].data(), o0, o1);
    }
  }
  // fn(t, first, end) on each thread's share of the n planes (or spectrum rows).
  template <class F>
  void by_planes(F&& fn) {
#pragma omp parallel num_threads(nt_)
    {
      const int t = omp_get_thread_num();
      const auto [k0, k1] = share(hi_ - lo_, t, omp_get_num_threads());
      fn(t, lo_ + k0, lo_ + k1);
    }
  }
  // (51)-(53) on w, its pressure into q; next: w is u^{n+1}, kept as the next step's u^n.
  void project(timer& t, vec_field<T>& w, scalar_field<T>& q, bool next) {
    divergence(T(cfg_.rho / cfg_.dt), w);
    t.lap(ph_project);
    solve_poisson(q.data(), &t);  // (53)
    const T scale = T(cfg_.dt / cfg_.rho);
    if (mp_) {
      T* pf[1] = {q.data()};
      mp_->ghosts(g_, pf, 1, 1, 1), t.lap(ph_comm);
    }
    by_planes([&](int, int k0, int k1) {  // (51)-(52), then u^{n+1} kept while in cache
      for (int k = k0; k < k1; ++k) {
        if (cfg_.simd)
          simd::grad_correct(q.data(), h_, scale, view(w), k, k + 1);
        else
          ref::grad_correct(q.data(), h_, scale, view(w), k, k + 1);
        for (int c = 0; c < 3 && next; ++c)
          std::copy(w[c] + g_.slot(k), w[c] + g_.slot(k) + g_.sz, un_[c] + g_.slot(k));
      }
    });
    un_valid_ = next;  // the next step's u^n
    ghosts_ok_ = false;
    t.lap(ph_project);
  }
  // L out = rhs_ (the Fourier-Toeplitz solve; under MPI with its transposes), timed if t.
  void solve_poisson(T* out, timer* t) {
    const auto lap = [&](int ph) {
      if (t) t->lap(ph);
    };
    by_planes([&](int, int k0, int k1) { poisson_.forward(rhs_.data(), k0, k1); });
    lap(ph_fft);
    if (mp_) mp_->transpose_spectrum(poisson_.spec(), poisson_.rows(), true), lap(ph_comm);
    by_planes([&](int th, int k0, int k1) { poisson_.zsolve(k0, k1, th); });  // each rank its rows
    lap(ph_zsolve);
    if (mp_) mp_->transpose_spectrum(poisson_.spec(), poisson_.rows(), false), lap(ph_comm);
    by_planes([&](int, int k0, int k1) { poisson_.inverse(out, k0, k1); });
    lap(ph_fft);
  }
  // sum f dq ds over the markers: per plane index of this rank's planes in marker order, then
  // the planes in order (the same bits for any P).
  void force_sum(ib_fibers<T>& fib, T out[3]) {
    const marker_set<T>& mk = fib.lattice();
    const marker_sort& so = fib.lattice_sort();
    for (int c = 0; c < 3; ++c) {
      plane_values_.assign(g_.n, 0.0);
      for (int k = lo_; k < hi_; ++k) {
        T s = 0;
        for (int m = so.plane_begin(k); m < so.plane_end(k); ++m) s += mk.f[c][m];
        plane_values_[k] = double(s);
      }
      if (mp_) mp_->gather_plane_values(plane_values_);
      T s = 0;
      for (int k = 0; k < g_.n; ++k) s += T(plane_values_[k]);
      out[c] = s;
    }
  }
  void divergence(T scale, const vec_field<T>& w) {  // rhs = scale D.w
    by_planes([&](int, int k0, int k1) {
      if (cfg_.simd)
        simd::divergence(view(w), h_, scale, rhs_.data(), k0, k1);
      else
        ref::divergence(view(w), h_, scale, rhs_.data(), k0, k1);
    });
  }
  // v = the fluid step's response to the markers' forces mk.f alone, A(dt/rho S f): spreading
  // at X^n, the sweeps convected by u^n, the projection (q its pressure). Linear in f.
  void response(ib_fibers<T>& fib, vec_field<T>& v, scalar_field<T>& q, timer& t) {
    by_planes([&](int, int k0, int k1) {
      for (int s = 0; s < 3; ++s)
        std::fill(v[s] + g_.slot(k0), v[s] + g_.slot(k0) + (k1 - k0) * g_.sz, T(0));
    });
    t.lap(ph_krylov);
    spread_forces(fib, v), t.lap(ph_spread);
    sweep(0, v), t.lap(ph_adi_x), sweep(1, v), t.lap(ph_adi_y);
    zsweep(v, t, q.data());  // (MPI: the factors in q and rhs_, the step's p kept)
    project(t, v, q, false);
  }

  step_config cfg_;
  T h_, dt_;
  grid_shape g_;
  int nt_;

 public:
  vec_field<T> u;  // the velocity between steps

 private:
  vec_field<T> un_;
  scalar_field<T> rhs_, p_;
  fourier_toeplitz<T> poisson_;
  vec_field<T> a_;  // the vector potential, or spreading's g (divfree)
  std::unique_ptr<vector_potential<T>> vp_;
  T mean_[3] = {0, 0, 0};                          // u's mean, with a_
  bool un_valid_ = false;                          // un_ holds u (saved by the last projection)
  bool a_valid_ = false;                           // a_ holds u's potential
  bool p_physical_ = true;                         // p_ is the fluid's (physical_pressure)
  std::array<aligned_vector<T>, 3> xn_, total_f_;  // divfree: X^n and the force, for it
  aligned_vector<T> wkd_;                          // and the implicit correction's force
  std::vector<double> plane_values_;               // a value per plane (sums, in plane order)
  std::vector<int> owners_;                        // the spreading threads' planes
  std::vector<aligned_vector<T>> line_;            // ADI scratch, one per thread
  slabs* mp_;                                      // the MPI slabs (nullptr: one process)
  int lo_, hi_;                                    // this rank's planes (and z-lines' rows)
  bool ghosts_ok_ = false;                         // u's ghost planes are u's
  std::unique_ptr<slab_zlines<T>> zl_;             // the pipelined z-lines (MPI)
  std::unique_ptr<implicit_coupling<T>> im_;       // the implicit coupling's solver (or none)
};

}  // namespace ff
