// The immersed-boundary time step of Peskin & McQueen (1989), Eqs. (44)-(54), on OpenMP threads.
// Every phase is one parallel region over independent instances (points, fiber lanes, planes,
// lines, Fourier rows); spreading runs colored buckets. Shares are taken of the team actually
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
#include "kernels/poisson.hpp"
#include "kernels/spread.hpp"
#include "kernels/stencil.hpp"
#include "solver/markers.hpp"
#include "solver/phases.hpp"
#include "solver/scatter.hpp"
#include "solver/setup.hpp"

namespace ff {

// A group of fibers: positions X^n, predictor X0 = X^n + dt U^n, velocity U, force f*; Newton
// workspaces, one per thread.
template <class T>
struct fiber_group {
  fiber_block<T> X, X0, U, f;
  tension_law<T> law;
  T ds, dq;
  int offset = 0;  // its first fiber point in the solver's numbering (k * nf + l within)
  std::vector<ref::newton_work<T>> work;
  std::vector<simd::newton_work<T>> swork;
};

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
        un_(g_),
        rhs_(g_),
        p_(g_),
        poisson_(g_, h_, cfg.simd, nt_),
        buckets_(cfg.n, cfg.y_blocks) {
    for (int t = 0; t < nt_; ++t) line_.emplace_back(adi_scratch_size<T>(cfg.n));
    for (const auto& gi : init) add_group(gi);
    mk.resize(points_);
    x2_ = y2_ = z2_ = mk.x;
    mpoint_.resize(points_), mpoint2_.resize(points_), pslot_.resize(points_);
    for (int p = 0; p < points_; ++p) {  // markers start in point order
      const fiber_group<T>& fg = groups[pg_[p]];
      mk.x[p] = fg.X.x[pq_[p]], mk.y[p] = fg.X.y[pq_[p]], mk.z[p] = fg.X.z[pq_[p]];
      mpoint_[p] = pslot_[p] = p;
    }
    sort_.resize(mk.count, buckets_, nt_);
    order_ = buckets_.colors;  // sized once: largest_first only reorders
    planes_.resize(g_.n);
  }

  // One step (44)-(54). Returns the Newton iterations (max over fibers), -1 if Newton failed.
  int step() {
    timer t{phase_seconds};
    load_markers();  // X^n, plane indices, the sort into buckets
    t.lap(ph_update);
    interpolate();  // (45): U^n = sum u^n delta_h(x - X^n) h^3
    t.lap(ph_interp);
    predict();                          // X0 = X^n + dt U^n
    const int its = implicit_forces();  // (44)-(47), (55): f* by Newton
    t.lap(ph_newton);
    if (its < 0) return its;
    if (!un_valid_) save_un();  // u^n convects the sweeps (else kept by the last projection)
    t.lap(ph_adi_x);
    spread_forces();  // (48)-(49): u = u^n + dt/rho F*, the colored scatter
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
  int threads() const { return nt_; }

  // max |D.u| over the lattice.
  double max_divergence() {
    divergence(T(1));
    return over_planes([&](index_t q, double& m) { m = std::max(m, double(std::abs(rhs_.v[q]))); },
                       [](double a, double b) { return std::max(a, b); });
  }
  // Kinetic energy 1/2 rho sum |u|^2 h^3 and max |u|.
  void energy(double& ke, double& umax) {
    const double s = over_planes([&](index_t q, double& a) { a += speed2(q); },
                                 [](double a, double b) { return a + b; });
    const double m = over_planes([&](index_t q, double& a) { a = std::max(a, speed2(q)); },
                                 [](double a, double b) { return std::max(a, b); });
    ke = 0.5 * cfg_.rho * s * double(h_) * h_ * h_;
    umax = std::sqrt(m);
  }
  const scalar_field<T>& pressure() const { return p_; }

  // The fiber groups, their positions X^n brought up to date from the markers.
  const std::vector<fiber_group<T>>& fibers() {
    if (stale_) {
      for_markers([&](fiber_group<T>& fg, index_t q, int m) {
        fg.X.x[q] = mk.x[m], fg.X.y[q] = mk.y[m], fg.X.z[q] = mk.z[m];
      });
      for (auto& fg : groups) fg.X.fill_padding();
      stale_ = false;
    }
    return groups;
  }

  // The velocity. Set it before the first step, or call velocity_changed() after setting it.
  vec_field<T> u;
  void velocity_changed() { un_valid_ = false; }
  marker_set<T> mk;

 private:
  std::vector<fiber_group<T>> groups;
  void add_group(const group_init& gi) {
    fiber_group<T> fg;
    fg.X = fg.X0 = fg.U = fg.f = fiber_block<T>(gi.nf, gi.np);
    for (int k = 0; k < gi.np; ++k)
      for (int l = 0; l < gi.nf; ++l) {
        const size_t s = size_t(k) * gi.nf + l;
        const index_t d = fg.X.view().at(k, l);
        fg.X.x[d] = T(gi.x[s]), fg.X.y[d] = T(gi.y[s]), fg.X.z[d] = T(gi.z[s]);
        pg_.push_back(int(groups.size())), pq_.push_back(d);
      }
    fg.offset = points_;
    points_ += gi.nf * gi.np;
    for (int k = 0; k < gi.np; ++k) rows_.push_back({int(groups.size()), k});
    fg.X.fill_padding();
    fg.law = {gi.law.kind, T(gi.law.k), T(gi.law.t0)};
    fg.ds = T(gi.ds), fg.dq = T(gi.dq);
    if (cfg_.simd)  // only the workspaces of the kernels in use
      fg.swork.resize(nt_);
    else
      fg.work.resize(nt_);
    for (auto& w : fg.swork) w.resize(gi.np);
    for (auto& w : fg.work) w.resize(gi.np);
    const int lanes = cfg_.simd ? simd::width<T> : 1;
    for (int l = 0; l < gi.nf; l += lanes) items_.push_back({int(groups.size()), l});
    groups.push_back(std::move(fg));
  }
  double speed2(index_t q) const {
    return double(u.c[0][q]) * u.c[0][q] + double(u.c[1][q]) * u.c[1][q] +
           double(u.c[2][q]) * u.c[2][q];
  }
  // fn(q, acc) over every node, reduced per plane in parallel, then plane by plane in order.
  template <class F, class R>
  double over_planes(F&& fn, R&& reduce) {
#pragma omp parallel for schedule(static) num_threads(nt_)
    for (int k = 0; k < g_.n; ++k) {
      double a = 0;
      for (int j = 0; j < g_.n; ++j)
        for (int i = 0; i < g_.n; ++i) fn(g_.at(i, j, k), a);
      planes_[k] = a;
    }
    double r = 0;
    for (double v : planes_) r = reduce(r, v);
    return r;
  }
  // fn(group, its element q, the point's marker slot m, point p) for every fiber point, in
  // parallel over the rows (point k of every fiber) of the groups.
  template <class F>
  void for_points(F&& fn) {
    const int nr = int(rows_.size());
#pragma omp parallel for schedule(static) num_threads(nt_)
    for (int r = 0; r < nr; ++r) {
      fiber_group<T>& fg = groups[rows_[r].group];
      const int k = rows_[r].lane, nf = fg.X.nf, p0 = fg.offset + k * nf;
      const index_t q0 = index_t(k) * fg.X.ld;
      const int* slot = pslot_.data() + p0;
      for (int l = 0; l < nf; ++l) fn(fg, q0 + l, slot[l], p0 + l);
    }
  }
  // fn(group, element q, marker m) in marker order: each thread writes its own stretch of the
  // marker arrays (scattered writes from two threads would share cache lines).
  template <class F>
  void for_markers(F&& fn) {
#pragma omp parallel for schedule(static) num_threads(nt_)
    for (int m = 0; m < points_; ++m) {
      const int p = mpoint_[m];
      fn(groups[pg_[p]], pq_[p], m);
    }
  }
  // The markers hold X^n (in their order); every step they are counting-sorted again by
  // bucket-major lattice cell, stably in their previous order: the buckets of the colored
  // scatter are contiguous, neighbours in the list are neighbours on the lattice, and the
  // permutation is nearly the identity (few points change cells), so it streams.
  void load_markers() {
    const int n = g_.n;
#pragma omp parallel num_threads(nt_)
    {
      const int t = omp_get_thread_num();
      const auto [m0, m1] = share(points_, t, omp_get_num_threads());
      for (int m = m0; m < m1; ++m)
        sort_.key[m] = buckets_.rank[size_t(ref::plane_index(mk.z[m], h_, n)) * n +
                                     ref::plane_index(mk.y[m], h_, n)];
      sort_.count(t, m0, m1);
#pragma omp barrier
#pragma omp single
      sort_.prefix(buckets_, omp_get_num_threads());
      sort_.place(t, m0, m1);
#pragma omp barrier
      for (int m = m0; m < m1; ++m) {  // the same share, now of the new places
        const int o = sort_.point[m], p = mpoint_[o];
        x2_[m] = mk.x[o], y2_[m] = mk.y[o], z2_[m] = mk.z[o];
        mpoint2_[m] = p, pslot_[p] = m;
        mk.plane[m] = ref::plane_index(z2_[m], h_, n);
      }
    }
    std::swap(mk.x, x2_), std::swap(mk.y, y2_), std::swap(mk.z, z2_);
    std::swap(mpoint_, mpoint2_);
  }
  // The markers m0 <= m < m0 + count.
  point_view<T> markers(int m0, int count) const {
    return {mk.x.data() + m0, mk.y.data() + m0, mk.z.data() + m0, count};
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
        simd::interp(cfg_.kernel, view(std::as_const(u)), h_, markers(m0, count), U);
      else
        ref::interp(cfg_.kernel, view(std::as_const(u)), h_, markers(m0, count), U);
    }
  }
  void predict() {
    for_points([&](fiber_group<T>& fg, index_t q, int m, int) {
      fg.X0.x[q] = mk.x[m] + dt_ * mk.u[0][m];
      fg.X0.y[q] = mk.y[m] + dt_ * mk.u[1][m];
      fg.X0.z[q] = mk.z[m] + dt_ * mk.u[2][m];
    });
    for (auto& fg : groups) fg.X0.fill_padding();
  }
  newton_params<T> params(const fiber_group<T>& fg) const {
    // (46) with dq for da (a layer, Eq. 11), times dt^2 as in (55)
    const double c = 3.0 / (8.0 * h_);
    const double lam = cfg_.dt * cfg_.dt * cfg_.beta * fg.dq * fg.ds * c * c * c / cfg_.rho;
    const double tol = cfg_.newton_tol > 0 ? cfg_.newton_tol : (sizeof(T) == 8 ? 1e-10 : 1e-4);
    return {T(lam), T(tol * h_), cfg_.newton_max_iter, cfg_.newton_fixed_point};
  }
  // Newton on the work items (a lane batch of a group, or one fiber with ref::) in parallel.
  int implicit_forces() {
    int worst = 0, failed = 0;
    const int ni = int(items_.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(nt_) reduction(max : worst, failed)
    for (int i = 0; i < ni; ++i) {
      auto& fg = groups[items_[i].group];
      const int t = omp_get_thread_num(), l = items_[i].lane;
      const int it = cfg_.simd ? simd::newton_lanes(fg.law, fg.ds, params(fg), fg.X0.cview(),
                                                    fg.f.view(), l, fg.swork[t])
                               : ref::newton_fiber(fg.law, fg.ds, params(fg), fg.X0.cview(),
                                                   fg.f.view(), l, fg.work[t]);
      worst = std::max(worst, it), failed = std::max(failed, int(it < 0));
    }
    if (failed) return -1;
    for_markers([&](fiber_group<T>& fg, index_t q, int m) {
      const T w = fg.dq * fg.ds;
      mk.f[0][m] = w * fg.f.x[q], mk.f[1][m] = w * fg.f.y[q], mk.f[2][m] = w * fg.f.z[q];
    });
    return worst;
  }
  // u^n saved, then the colored scatter: the buckets of one color in parallel, color by color.
  // u^n, the sweeps' convection coefficients, before the forces are added.
  void save_un() {
    const index_t size = g_.size();
#pragma omp parallel num_threads(nt_)
    {
      const auto [q0, q1] = share(size, omp_get_thread_num(), omp_get_num_threads());
      for (int s = 0; s < 3; ++s) std::copy(u.c[s].begin() + q0, u.c[s].begin() + q1, un_[s] + q0);
    }
  }
  void spread_forces() {
    const T scale = T(cfg_.dt / cfg_.rho);
    const T* f[3] = {mk.f[0].data(), mk.f[1].data(), mk.f[2].data()};
    largest_first(buckets_, sort_, order_);
#pragma omp parallel num_threads(nt_)
    colored_spread(cfg_.simd, cfg_.kernel, markers(0, points_), f, order_, sort_, h_, scale,
                   view(u));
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
  void advance() {  // in marker order, contiguous; the groups' X follow on demand (fibers())
#pragma omp parallel num_threads(nt_)
    {
      const auto [m0, m1] = share(points_, omp_get_thread_num(), omp_get_num_threads());
      for (int m = m0; m < m1; ++m)
        mk.x[m] += dt_ * mk.u[0][m], mk.y[m] += dt_ * mk.u[1][m], mk.z[m] += dt_ * mk.u[2][m];
    }
    stale_ = true;
  }

  struct work_item {
    int group, lane;  // a group's lane batch (simd) or fiber (ref) for Newton; or a point row
  };
  vec_field<T> un_;
  scalar_field<T> rhs_, p_;
  fourier_toeplitz<T> poisson_;
  scatter_buckets buckets_;
  marker_sort sort_;
  std::vector<std::vector<int>> order_;  // the buckets of each color, largest first
  int points_ = 0;
  aligned_vector<T> x2_, y2_, z2_;       // the markers' positions while they are re-sorted
  std::vector<int> mpoint_, mpoint2_;    // the fiber point of each marker (and while re-sorted)
  std::vector<int> pslot_;               // the marker of each fiber point
  bool stale_ = false;                   // the groups' X behind the markers
  bool un_valid_ = false;                // un_ holds u (saved by the last projection)
  std::vector<int> pg_;                  // group of each fiber point
  std::vector<index_t> pq_;              // its element in the group's arrays
  std::vector<work_item> rows_;          // (group, point k): the fiber-point loops' items
  std::vector<work_item> items_;         // Newton's
  std::vector<aligned_vector<T>> line_;  // ADI scratch, one per thread
  std::vector<double> planes_;           // per-plane partial reductions
};

}  // namespace ff
