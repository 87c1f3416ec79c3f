// The lattice side of the phases schedule: its arrays (this part's planes and their ghosts) and
// the phases a step is made of, each a parallel region over independent instances (planes,
// lines, Fourier rows): the sweeps (50), the projection (51)-(53), the spreading (48) by plane
// owners, the vector potential M of the divergence-free pair, and per-plane sums. What crosses
// to other parts of the lattice goes through the partition (ghost planes, transposes, plane
// values in plane order).
#pragma once
#include <omp.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "kernels/adi.hpp"
#include "kernels/fourier_toeplitz.hpp"
#include "kernels/stencil.hpp"
#include "kernels/vector_potential.hpp"
#include "solver/step/body_force.hpp"
#include "solver/step/fibers.hpp"
#include "solver/step/partition.hpp"
#include "solver/step/sources.hpp"

namespace ff {

template <class T>
class phases_lattice {
 public:
  phases_lattice(const step_config& cfg, int threads, partition<T>& parts)
      : cfg_(cfg),
        h_(T(1) / cfg.n),
        dt_(T(cfg.dt)),
        parts_(parts),
        g_(parts.shape()),
        nt_(threads),
        lo_(parts.k0()),
        hi_(parts.k1()),
        u(g_),
        un_(g_),
        rhs_(g_),
        p_(g_),
        poisson_(g_, h_, cfg.simd, nt_, -1, lo_, hi_),
        a_(divfree(cfg) ? g_ : grid_shape{}),
        zl_(parts.zlines(g_, cfg.simd, nt_)),
        body_(cfg.body_force, cfg.n) {
    if (divfree(cfg)) vp_ = std::make_unique<vector_potential<T>>(g_, cfg.simd, nt_, lo_, hi_);
    if (!cfg.sources.empty())
      src_ = std::make_unique<lattice_sources<T>>(
          cfg.sources, g_, lo_, hi_, cfg.convection ? cfg.rho : 0.0, double(coeffs().nu),
          cfg.dt);  // (the sweeps' own a, as they take it)
    for (int t = 0; t < nt_; ++t) line_.emplace_back(adi_scratch_size<T>(cfg.n));
    // The Poisson spectrum (this part's planes, its rows) may live in u^n's arrays, free from
    // the z-sweep to the end of the projection (which refills them); not with the implicit
    // coupling, whose products are convected by u^n after the projection.
    if (cfg.spectrum_in_un && cfg.coupling != coupling_kind::implicit)
      poisson_.lend(un_[0], un_[1], std::size_t(g_.size()));
  }

  const grid_shape& shape() const { return g_; }
  const scalar_field<T>& pressure() const { return p_; }
  // [[sources]] (nullptr: none), and the time their strengths are taken at (the step's t^{n+1}).
  lattice_sources<T>* sources() { return src_.get(); }
  void set_source_time(double t) { src_time_ = t; }
  // The pressure's and the Poisson step's bytes besides the arrays of u.
  std::size_t spectrum_bytes() const { return poisson_.bytes(); }
  op_counts ops;  // the operations applied since construction

  // Per plane k: the sum and max of value(q) >= 0 over its nodes (in node order); each part
  // its planes, then every plane's to every part.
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
    parts_.plane_values(sum), parts_.plane_values(max);
  }

  // The sum of a value per plane (this part's filled), in plane order, every part alike.
  double plane_sum(std::vector<double>& v) {
    parts_.plane_values(v);
    double s = 0;
    for (int k = 0; k < g_.n; ++k) s += v[k];
    return s;
  }

 protected:
  static bool divfree(const step_config& c) { return c.interaction == interaction_kind::divfree; }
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
  // fn(t, first, end) on each thread's share of this part's planes (or spectrum rows).
  template <class F>
  void by_planes(F&& fn) {
#pragma omp parallel num_threads(nt_)
    {
      const int t = omp_get_thread_num();
      const auto [k0, k1] = share(hi_ - lo_, t, omp_get_num_threads());
      fn(t, lo_ + k0, lo_ + k1);
    }
  }
  // The ghost planes of nf arrays: below, above.
  void ghosts(std::initializer_list<T*> f, int below, int above) {
    T* const* a = f.begin();
    parts_.ghosts(g_, a, int(f.size()), below, above);
  }
  adi_coeffs<T> coeffs() const {
    return {T(cfg_.mu * cfg_.dt / (cfg_.rho * double(h_) * h_)),
            cfg_.convection ? dt_ / (T(2) * h_) : T(0)};
  }
  // (50) along x (s = 0) or y (1): each thread its share of the planes, own scratch.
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
  // (50) along z (the z-lines may cross the parts: partition.hpp), then w's ghost planes for
  // D.w. factors: an array free for the z-lines' factors besides rhs_ (else the pressure's).
  void zsweep(vec_field<T>& w, timer& t, T* factors = nullptr) {
    T* d[3] = {w[0], w[1], w[2]};
    zl_->sweep(coeffs(), un_[2], d, rhs_.data(), factors ? factors : p_.data());
    t.lap(ph_adi_z);
    ghosts({w[2]}, 1, 1), t.lap(ph_comm);
  }
  // (51)-(53) on w, its pressure into q; next: w is u^{n+1}, kept as the next step's u^n.
  // sources: D.w = sum Q s (their strengths at time, solved with it: sources.hpp).
  void project(timer& t, vec_field<T>& w, scalar_field<T>& q, bool next, bool sources = false,
               double time = 0, const T* phi = nullptr) {
    if (sources && src_ && !src_->ready()) setup_sources();
    divergence(T(cfg_.rho / cfg_.dt), w);
    t.lap(ph_project);
    solve_poisson(q.data(), &t);  // (53)
    if (sources && src_) couple_sources(q, time, phi);
    const T scale = T(cfg_.dt / cfg_.rho);
    ghosts({q.data()}, 1, 1), t.lap(ph_comm);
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
    t.lap(ph_project);
  }
  // L out = rhs_ (the Fourier-Toeplitz solve, each part its rows of the z-systems), timed if t.
  void solve_poisson(T* out, timer* t) {
    const auto lap = [&](int ph) {
      if (t) t->lap(ph);
    };
    ++ops.poisson_solves;
    by_planes([&](int, int k0, int k1) { poisson_.forward(rhs_.data(), k0, k1); });
    lap(ph_fft);
    parts_.transpose(poisson_.spec(), poisson_.rows(), true), lap(ph_comm);
    by_planes([&](int th, int k0, int k1) { poisson_.zsolve(k0, k1, th); });
    lap(ph_zsolve);
    parts_.transpose(poisson_.spec(), poisson_.rows(), false), lap(ph_comm);
    by_planes([&](int, int k0, int k1) { poisson_.inverse(out, k0, k1); });
    lap(ph_fft);
  }
  void divergence(T scale, const vec_field<T>& w) {  // rhs = scale D.w
    by_planes([&](int, int k0, int k1) {
      if (cfg_.simd)
        simd::divergence(view(w), h_, scale, rhs_.data(), k0, k1);
      else
        ref::divergence(view(w), h_, scale, rhs_.data(), k0, k1);
    });
  }
  // The sources' unit responses (a Poisson solve each, once) and the pressures they see.
  void setup_sources() {
    src_->setup(
        [&](std::size_t j, scalar_field<T>& out) {
          by_planes([&](int, int k0, int k1) {
            std::fill(rhs_.v.begin() + g_.slot(k0),
                      rhs_.v.begin() + g_.slot(k0) + (k1 - k0) * g_.sz, T(0));
            src_->add(src_->unit(j), -cfg_.rho / cfg_.dt, rhs_.data(), k0, k1);
          });
          solve_poisson(out.data(), nullptr);
        },
        [&](std::vector<double>& v) { return plane_sum(v); });
  }
  // q* (the solve's, no source) into q* + sum Q_j q_j with the strengths the loads set (phi:
  // the pressure's part q lacks, the divergence-free pair's fibers' load).
  void couple_sources(scalar_field<T>& q, double time, const T* phi) {
    std::vector<double> b(src_->size());
    const auto sum = [&](std::vector<double>& v) { return plane_sum(v); };
    for (std::size_t i = 0; i < b.size(); ++i)
      b[i] = src_->average(i, q.data(), sum) + (phi ? src_->average(i, phi, sum) : 0.0);
    src_->solve(b, time);
    by_planes([&](int, int k0, int k1) { src_->add_pressure(q.data(), k0, k1); });
  }
  // The markers' forces times scale added into `into` (zeroed first if zero): each thread its
  // planes, cut where the markers that reach them balance (paper: by delta_h even with the
  // divergence-free pair, whose own spreading is g).
  void spread_by_owners(ib_fibers<T>& fib, vec_field<T>& into, T scale, bool zero,
                        bool paper = false) {
    ++ops.spreadings;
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
  // (49): w += dt/rho times the body force, this part's planes (none: nothing).
  void add_body_force(vec_field<T>& w) {
    if (!body_.on()) return;
    const T scale = T(cfg_.dt / cfg_.rho);
    by_planes([&](int, int k0, int k1) {
      for (int k = k0; k < k1; ++k) body_.add(view(w), k, scale);
    });
  }
  // out = M in (and mean: in's mean); add given: out += M in + add at the nodes. The planes'
  // sums (their transforms' (0, 0) coefficients) give the mean, in plane order.
  void apply_m(const vec_view<const T>& in, const vec_view<T>& out, T* mean = nullptr,
               const T* add = nullptr) {
    ++ops.vector_potential;
    by_planes([&](int, int k0, int k1) { vp_->forward(in, k0, k1); });
    for (int c = 0; c < 3; ++c) parts_.transpose(vp_->planes(c), vp_->rows(c), true);
    for (int c = 0; mean && c < 3; ++c) {
      plane_values_.assign(g_.n, 0.0);
      for (int k = lo_; k < hi_; ++k) plane_values_[k] = vp_->plane_sum(c, k);
      parts_.plane_values(plane_values_);
      double sm = 0;
      for (int k = 0; k < g_.n; ++k) sm += plane_values_[k];
      mean[c] = T(sm / (double(g_.n) * g_.n * g_.n));
    }
    by_planes([&](int t, int k0, int k1) { vp_->columns(k0, k1, t); });  // (this part's rows)
    for (int c = 0; c < 3; ++c) parts_.transpose(vp_->planes(c), vp_->rows(c), false);
    by_planes([&](int t, int k0, int k1) { vp_->inverse(out, k0, k1, t, add); });
  }
  // a_ = M v and v's mean, with a_'s ghost planes for the interpolation.
  void potential_of(const vec_view<const T>& v, T mean[3]) {
    apply_m(v, view(a_), mean);
    ghosts({a_[0], a_[1], a_[2]}, 1, 2);
  }
  // sum f dq ds over the markers: per plane index of this part's planes in marker order, then
  // the planes in order (the same bits for any count of parts).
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
      parts_.plane_values(plane_values_);
      T s = 0;
      for (int k = 0; k < g_.n; ++k) s += T(plane_values_[k]);
      out[c] = s;
    }
  }

  step_config cfg_;
  T h_, dt_;
  partition<T>& parts_;
  grid_shape g_;
  int nt_, lo_, hi_;  // threads; this part's planes (and Poisson rows)

 public:
  vec_field<T> u;  // the velocity between steps

 protected:
  vec_field<T> un_;
  scalar_field<T> rhs_, p_;
  fourier_toeplitz<T> poisson_;
  vec_field<T> a_;  // the vector potential, or spreading's g (divfree)
  std::unique_ptr<vector_potential<T>> vp_;
  std::unique_ptr<zline_sweep<T>> zl_;       // the z-lines of (50)
  body_force body_;                          // the fluid's body force (or none)
  std::unique_ptr<lattice_sources<T>> src_;  // [[sources]] (or none)
  double src_time_ = 0;
  std::vector<double> plane_values_;     // a value per plane (sums, in plane order)
  std::vector<int> owners_;              // the spreading threads' planes
  std::vector<aligned_vector<T>> line_;  // ADI scratch, one per thread
};

}  // namespace ff
