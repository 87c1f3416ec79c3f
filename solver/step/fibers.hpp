// The fiber side of a step, shared by both schedules: the markers (sorted by plane), the
// predictor X0 = X^n + dt U^n, the implicit fiber forces (44)-(47) by Newton on lane batches,
// and the two interaction kernels on a lattice view (any plane range, any ring of planes).
#pragma once
#include <omp.h>

#include <algorithm>
#include <array>
#include <functional>
#include <memory>
#include <vector>

#include "kernels/fiber_jacobian.hpp"
#include "kernels/interp.hpp"
#include "kernels/newton.hpp"
#include "solver/step/fiber_markers.hpp"
#include "solver/step/fiber_share.hpp"
#include "solver/step/partition.hpp"
#include "solver/step/phases.hpp"
#include "solver/step/scatter.hpp"

namespace ff {

template <class T>
class ib_fibers {
 public:
  // The fibers of this part of the lattice (all of them in one part: fiber_share.hpp).
  ib_fibers(const step_config& cfg, int threads, const std::vector<group_init>& init,
            partition<T>& parts)
      : cfg_(cfg),
        h_(T(1) / cfg.n),
        dt_(T(cfg.dt)),
        nt_(threads),
        parts_(parts),
        share_(init, lanes(cfg), parts.parts()),
        fm_(cfg.n, nt_, cfg.simd, share_.owned(init, parts.part())),
        mk(fm_.mk) {
    for (size_t g = 0; g < fm_.groups.size(); ++g)
      for (int l = 0; l < fm_.groups[g].X.nf; l += lanes(cfg)) items_.push_back({int(g), l});
    if (cfg.coupling == coupling_kind::implicit) fm_.keep_corrections();
    rt_ = parts.routes(fm_);
  }
  static int lanes(const step_config& c) { return c.simd ? simd::width<T> : 1; }  // Newton's items
  bool corrections() const { return cfg_.coupling == coupling_kind::implicit; }   // groups' d

  // The markers the lattice of this part's planes sees: X^n by plane, sorted (one part: the
  // owned markers themselves).
  void route() { rt_->route(h_); }
  const marker_sort& lattice_sort() const { return rt_->sorted(); }
  marker_set<T>& lattice() { return lat(); }  // the markers the lattice sees (sorted)
  int lattice_markers() const { return rt_->count(); }
  // U at the markers of this part's planes from u (its planes and ghosts), and to the points'
  // owners. (mean: the divergence-free pair's, u its potential; send = false: U stays with the
  // lattice's markers, as the implicit coupling's products want it.)
  // extra(x, y, z, v) adds a velocity v at each marker besides (the sources' potential flow).
  void interpolate_lattice(const vec_view<const T>& u, const T* mean = nullptr, bool send = true,
                           const std::function<void(double, double, double, double*)>& extra = {}) {
    interpolate_range(u, rt_->first(), rt_->last(), mean);
    if (extra) {
      marker_set<T>& L = lat();
      for (int m = rt_->first(); m < rt_->last(); ++m) {
        double v[3] = {0, 0, 0};
        extra(double(L.x[m]), double(L.y[m]), double(L.z[m]), v);
        for (int c = 0; c < 3; ++c) L.u[c][m] += T(v[c]);
      }
    }
    if (send) rt_->return_u();
  }

  // (45)/(54): U = sum u delta_h(x - X) h^3 of the markers m0 <= m < m0 + count into mk.u (each
  // thread its share of the batches of 64 when called from a team; else all of them).
  // The divergence-free interaction: u is the vector potential A, and U = curl interp A + mean,
  // mean[3] the lattice's mean velocity (divfree.hpp).
  void interpolate(const vec_view<const T>& u, int m0, int count, const T* mean = nullptr) {
    marker_set<T>& L = lat();
    T* U[3] = {L.u[0].data() + m0, L.u[1].data() + m0, L.u[2].data() + m0};
    for (T* c : U) std::fill(c, c + count, T(0));
    if (curl()) {
      const point_view<T> X = lat_markers(m0, count);
      cfg_.simd ? simd::curl_interp(u, h_, X, U) : ref::curl_interp(u, h_, X, U);
      for (int s = 0; s < 3; ++s)
        for (int m = 0; m < count; ++m) U[s][m] += mean[s];
    } else if (cfg_.simd)
      simd::interp(cfg_.kernel, u, h_, lat_markers(m0, count), U);
    else
      ref::interp(cfg_.kernel, u, h_, lat_markers(m0, count), U);
  }
  void interpolate_all(const vec_view<const T>& u, const T* mean = nullptr) {
    interpolate_batches(u, 0, mk.padded / batch_size, mean);
  }
  // The batches of 64 markers b0 <= b < b1, shared by the threads.
  void interpolate_batches(const vec_view<const T>& u, int b0, int b1, const T* mean = nullptr) {
#pragma omp parallel num_threads(nt_)
    {
      const auto [c0, c1] = share(b1 - b0, omp_get_thread_num(), omp_get_num_threads());
      interpolate(u, (b0 + c0) * batch_size, (c1 - c0) * batch_size, mean);
    }
  }
  // The markers m0 <= m < m1, shared by the threads in batches of 64 from m0 (each marker's U
  // is its own: the same bits in any batch).
  void interpolate_range(const vec_view<const T>& u, int m0, int m1, const T* mean = nullptr) {
#pragma omp parallel num_threads(nt_)
    {
      const int nb = (m1 - m0 + batch_size - 1) / batch_size;
      const auto [c0, c1] = share(nb, omp_get_thread_num(), omp_get_num_threads());
      const int a = m0 + c0 * batch_size, e = std::min(m1, m0 + c1 * batch_size);
      if (a < e) interpolate(u, a, e - a, mean);
    }
  }
  bool curl() const { return cfg_.interaction == interaction_kind::divfree; }
  // The laws and anchors at time t (the step's t^{n+1}: Newton evaluates them there).
  void set_time(double t) {
    for (auto& fg : fm_.groups) {
      if (fg.activation.on()) {
        fg.a = fg.activation.value(t);
        fg.law.t0 = T(fg.t0 * (1 - fg.activation.rest_shortening * fg.a));
        fg.law.ka = T(fg.a * fg.activation.active_stiffness);
      }
      const double two_pi = 6.283185307179586;
      for (size_t q = 0; q < fg.period.size(); ++q)
        if (fg.period[q] > 0) {
          const T s = T(std::sin(two_pi * t / fg.period[q]));
          fg.anchor.x[q] = fg.anchor0.x[q] + fg.amp.x[q] * s;
          fg.anchor.y[q] = fg.anchor0.y[q] + fg.amp.y[q] * s;
          fg.anchor.z[q] = fg.anchor0.z[q] + fg.amp.z[q] * s;
        }
    }
  }
  void predict() {  // X0 = X^n + dt U^n
    fm_.for_points([&](fiber_group<T>& fg, index_t q, int m) {
      fg.X0.x[q] = mk.x[m] + dt_ * mk.u[0][m];
      fg.X0.y[q] = mk.y[m] + dt_ * mk.u[1][m];
      fg.X0.z[q] = mk.z[m] + dt_ * mk.u[2][m];
    });
    for (auto& fg : fm_.groups) fg.X0.fill_padding();
  }
  // (44)-(47), (55): f* by Newton on the work items (a lane batch of a group, or one fiber with
  // ref::) in parallel, then each marker's force times dq ds. Returns the iterations (max over
  // fibers), -1 if Newton failed.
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
    int v[2] = {failed, worst};  // every part's, in one reduction
    parts_.max_over(v, 2);
    failed = v[0], worst = v[1];
    if (failed) return -1;
    fm_.for_each([&](fiber_group<T>& fg, index_t q, int m) {
      const T w = fg.dq * fg.ds;
      mk.f[0][m] = w * fg.f.x[q], mk.f[1][m] = w * fg.f.y[q], mk.f[2][m] = w * fg.f.z[q];
    });
    rt_->send_forces();
    return worst;
  }
  // (48)-(49), spreading by plane owners: planes [p0, p1), rows [j0, j1) of F += scale F*
  // (paper: by delta_h even with the divergence-free pair, whose own spreading is g).
  void spread(const vec_view<T>& F, T scale, int p0, int p1, int j0, int j1, bool paper = false) {
    marker_set<T>& L = lat();
    const T* f[3] = {L.f[0].data(), L.f[1].data(), L.f[2].data()};
    spread_planes(cfg_.simd, cfg_.kernel, lat_markers(0, L.count), f, lattice_sort(), p0, p1, j0,
                  j1, h_, scale, F, curl() && !paper);
  }
  // The markers of occurrence K of a plane index (scatter.hpp) into planes [lo, hi), rows
  // [j0, j1): one piece of a streamed pass.
  void spread_index(const vec_view<T>& F, T scale, int K, int lo, int hi, int j0, int j1) {
    const T* f[3] = {mk.f[0].data(), mk.f[1].data(), mk.f[2].data()};
    ff::spread_index(cfg_.simd, cfg_.kernel, fm_.markers(0, fm_.points()), f, fm_.sorted, K, lo, hi,
                     j0, j1, h_, scale, F, curl());
  }

  fiber_markers<T>& markers() { return fm_; }  // the points this part owns
  const fiber_markers<T>& markers() const { return fm_; }
  const fiber_share& shares() const { return share_; }
  // X^n of point k of fiber l of group g on every part: its owner's, the others adding 0 (a
  // collective call when the lattice has several parts).
  void point_position(int g, int l, int k, double x[3]) {
    double v[3] = {0, 0, 0};
    const std::vector<fiber_share::piece>& of = share_.of[parts_.part()];
    for (std::size_t i = 0; i < of.size(); ++i)
      if (of[i].group == g && l >= of[i].l0 && l < of[i].l1) {
        const fiber_group<T>& fg = fm_.groups[i];
        fm_.position(fg.offset + (l - of[i].l0) * fg.X.np + k, v);
      }
    for (int c = 0; c < 3; ++c) x[c] = parts_.sum_over(v[c]);
  }
  partition<T>& parts() const { return parts_; }

  // The implicit coupling (implicit.hpp), on vectors in marker order (x, y, z of the points in
  // turn). After Newton: the linearization point Z0 = X0 + lam f* (the paper's X*, where f* is
  // the force), and the guess: mk.f += dq ds K(Z0) d, d the last step's correction.
  void coupling_point() {
    if (lin_.size() != fm_.groups.size())
      for (const auto& fg : fm_.groups) lin_.push_back({fg.X, fg.X, fg.X});
    for (size_t g = 0; g < fm_.groups.size(); ++g) {
      const auto& fg = fm_.groups[g];
      const T lam = params(fg).lam;
      for (int c = 0; c < 3; ++c) {
        const auto& x0 = c == 0 ? fg.X0.x : c == 1 ? fg.X0.y : fg.X0.z;
        const auto& f = c == 0 ? fg.f.x : c == 1 ? fg.f.y : fg.f.z;
        auto& z = c == 0 ? lin_[g].z0.x : c == 1 ? lin_[g].z0.y : lin_[g].z0.z;
        for (size_t q = 0; q < z.size(); ++q) z[q] = x0[q] + lam * f[q];
      }
    }
    over_items([&](fiber_group<T>& fg, int g, int l, int) { jacobian(fg, g, fg.d, l); });
    fm_.for_points([&](fiber_group<T>& fg, index_t q, int m) {
      const fiber_block<T>& o = lin_[&fg - fm_.groups.data()].out;
      const T w = fg.dq * fg.ds;
      mk.f[0][m] += w * o.x[q], mk.f[1][m] += w * o.y[q], mk.f[2][m] += w * o.z[q];
    });
    rt_->send_forces();  // (Newton's f* went already)
  }
  // The coupling's vectors (x, y, z of the markers in turn): this part's interpolated markers,
  // coupling_size() lattice markers from coupling_first().
  int coupling_first() const { return rt_->first(); }
  int coupling_size() const { return rt_->last() - rt_->first(); }
  // Z0 + d, where the guess has the force, into z.
  void coupling_guess_point(T* const z[3]) {
    const std::array<T*, 3> o = owned();
    fm_.for_points([&](fiber_group<T>& fg, index_t q, int m) {
      const fiber_block<T>& z0 = lin_[&fg - fm_.groups.data()].z0;
      o[0][m] = z0.x[q] + fg.d.x[q], o[1][m] = z0.y[q] + fg.d.y[q], o[2][m] = z0.z[q] + fg.d.z[q];
    });
    owned_to_here(z);
  }
  // The step's correction d, added to the guess: the next step's guess.
  void coupling_keep(const T* const dd[3]) {
    const T* const* d = to_owned(dd);
    fm_.for_points([&](fiber_group<T>& fg, index_t q, int m) {
      fg.d.x[q] += d[0][m], fg.d.y[q] += d[1][m], fg.d.z[q] += d[2][m];
    });
    for (auto& fg : fm_.groups) fg.d.fill_padding();
  }
  // out = the markers' force change dq ds K(Z0) z (their mk.f for a spreading: every lattice
  // marker's, the copies other parts spread included).
  void coupling_jacobian(const T* const z[3], T* const out[3]) {
    to_groups(to_owned(z), &lin::in);
    over_items([&](fiber_group<T>& fg, int g, int l, int) { jacobian(fg, g, lin_[g].in, l); });
    from_groups(&lin::out, owned().data(), true);
    rt_->to_markers(cowned().data(), out);
  }
  // After the solve: U to the owners, and every marker's force back to F* + the guess's.
  void coupling_done() { rt_->return_u(), rt_->send_forces(); }
  // z = (I - lam_p K(Z0))^-1 r, lam_p from beta_p as (46) (the preconditioner).
  void coupling_precondition(const T* const r[3], T* const z[3], double beta_p) {
    to_groups(to_owned(r), &lin::in);
    over_items([&](fiber_group<T>& fg, int g, int l, int t) {
      newton_params<T> p = params(fg);
      p.lam = T(lam_of(fg, beta_p));
      cfg_.simd
          ? simd::coupling_precondition(fg.law, fg.ds, p, lin_[g].z0.cview(), lin_[g].in.cview(),
                                        lin_[g].out.view(), l, fg.swork[t])
          : ref::coupling_precondition(fg.law, fg.ds, p, lin_[g].z0.cview(), lin_[g].in.cview(),
                                       lin_[g].out.view(), l, fg.work[t]);
    });
    from_groups(&lin::out, owned().data(), false);
    owned_to_here(z);
  }

 private:
  std::array<aligned_vector<T>, 3> own_, lat_;  // a coupling vector at the owners, the markers
  std::array<T*, 3> owned() {
    for (auto& a : own_) a.resize(fm_.points());
    return {own_[0].data(), own_[1].data(), own_[2].data()};
  }
  std::array<const T*, 3> cowned() const {
    return {own_[0].data(), own_[1].data(), own_[2].data()};
  }
  const T* const* to_owned(const T* const v[3]) {  // this part's markers' v to the owners'
    rt_->to_owners(v, owned().data());
    own_ptr_ = cowned();
    return own_ptr_.data();
  }
  std::array<const T*, 3> own_ptr_{};
  void owned_to_here(T* const out[3]) {  // own_ to this part's interpolated markers
    for (auto& a : lat_) a.resize(lat().count);
    T* l[3] = {lat_[0].data(), lat_[1].data(), lat_[2].data()};
    rt_->to_markers(cowned().data(), l);
    for (int c = 0; c < 3; ++c) std::copy(l[c] + rt_->first(), l[c] + rt_->last(), out[c]);
  }
  struct lin {
    fiber_block<T> z0, in, out;  // the linearization point, a vector's and a result's
  };
  std::vector<lin> lin_;
  // out = K(Z0) z on Newton's work item (group g, lane batch or fiber l)
  void jacobian(fiber_group<T>& fg, int g, const fiber_block<T>& z, int l) {
    cfg_.simd ? simd::fiber_jacobian(fg.law, fg.ds, params(fg), lin_[g].z0.cview(), z.cview(),
                                     lin_[g].out.view(), l)
              : ref::fiber_jacobian(fg.law, fg.ds, params(fg), lin_[g].z0.cview(), z.cview(),
                                    lin_[g].out.view(), l);
  }
  void to_groups(const T* const v[3], fiber_block<T> lin::*b) {
    fm_.for_points([&](fiber_group<T>& fg, index_t q, int m) {
      fiber_block<T>& d = lin_[&fg - fm_.groups.data()].*b;
      d.x[q] = v[0][m], d.y[q] = v[1][m], d.z[q] = v[2][m];
    });
    for (auto& l : lin_) (l.*b).fill_padding();
  }
  void from_groups(fiber_block<T> lin::*b, T* const v[3], bool weight) {
    fm_.for_points([&](fiber_group<T>& fg, index_t q, int m) {
      const fiber_block<T>& d = lin_[&fg - fm_.groups.data()].*b;
      const T w = weight ? fg.dq * fg.ds : T(1);
      v[0][m] = w * d.x[q], v[1][m] = w * d.y[q], v[2][m] = w * d.z[q];
    });
  }
  template <class F>
  void over_items(F&& fn) {  // fn(group, its index, lane or fiber, thread) on Newton's items
    const int ni = int(items_.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(nt_)
    for (int i = 0; i < ni; ++i)
      fn(fm_.groups[items_[i].group], items_[i].group, items_[i].lane, omp_get_thread_num());
  }
  double lam_of(const fiber_group<T>& fg, double beta) const {  // (46) times dt^2
    const double c = 3.0 / (8.0 * h_);
    return cfg_.dt * cfg_.dt * beta * fg.dq * fg.ds * c * c * c / cfg_.rho;
  }
  newton_params<T> params(const fiber_group<T>& fg) const {
    // (46) with dq for da (a layer, Eq. 11), times dt^2 as in (55)
    const double lam = lam_of(fg, cfg_.beta);
    const double tol = cfg_.newton_tol > 0 ? cfg_.newton_tol : (sizeof(T) == 8 ? 1e-10 : 1e-4);
    newton_params<T> p{T(lam), T(tol * h_), cfg_.newton_max_iter, cfg_.newton_fixed_point, true};
    p.open = fg.open, p.bending = fg.bending;
    if (!fg.kappa.empty()) p.kappa = fg.kappa.data(), p.anchor = fg.anchor.cview();
    p.explicit_tethers = fg.explicit_tethers;
    return p;
  }
  struct work_item {
    int group, lane;  // a group's lane batch (simd) or fiber (ref) for Newton
  };
  marker_set<T>& lat() { return rt_->markers(); }
  point_view<T> lat_markers(int m0, int count) {
    const marker_set<T>& L = lat();
    return {L.x.data() + m0, L.y.data() + m0, L.z.data() + m0, count};
  }
  step_config cfg_;
  T h_, dt_;
  int nt_;
  partition<T>& parts_;
  fiber_share share_;
  fiber_markers<T> fm_;
  std::unique_ptr<marker_routes<T>> rt_;  // the points between their owners and the lattice

 public:
  marker_set<T>& mk;  // fm_'s markers

 private:
  std::vector<work_item> items_;
};

}  // namespace ff
