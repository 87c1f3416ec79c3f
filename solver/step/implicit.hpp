// The implicit coupling: the fiber force at X^{n+1} itself (backward Euler in the force, Newren,
// Fogelson, Guy & Kirby 2007), spreading and interpolation both at X^n. The fluid step is linear
// in the force, u^{n+1} = A(u^n) + A(dt/rho S F), so the step's positions X(Z) = X^n + dt J
// u^{n+1}(F(Z)) are a function of the positions Z where F is evaluated, and the step solves
// Z = X(Z). Linearized about the paper's X* = Z0 (where Newton found f*), F(Z) = F* + W K (Z - Z0)
// (W = dq ds, K = df/dX at Z0):
//   (I - dt J A (dt/rho) S W K) d = X(Z0) - Z0,
// by restarted GMRES from the last step's correction (its force rides in the paper's own fluid
// solve, so the guess costs no product), each product a spreading, a fluid solve and an
// interpolation, until the mismatch |Z - X^{n+1}| is at most rtol times the first and tol h
// rms. The paper's Newton, with beta
// near the fluid's local response (beta ~ 1), is the nonlinear preconditioner: it gives Z0;
// a linear one, its Newton matrix I - lam_p K(Z0) (kernels/fiber_jacobian.hpp), is an option
// (right, so the residual stays the true one). Each product's fluid field is kept: u^{n+1}, p
// and U follow by linearity without another fluid solve.
#pragma once
#include <omp.h>

#include <array>
#include <cmath>
#include <functional>
#include <utility>
#include <vector>

#include "layout/grid.hpp"
#include "solver/step/fibers.hpp"

namespace ff {

template <class T>
class implicit_coupling {
 public:
  implicit_coupling(const implicit_config& c, const grid_shape& g, T dt, int threads,
                    partition<T>& parts)
      : c_(c),
        g_(g),
        dt_(dt),
        nt_(threads),
        m_(std::min(c.restart, c.max_iter)),
        parts_(parts),
        k0_(parts.k0()),
        k1_(parts.k1()) {}

  // After the paper's step (u = u_0 and p = p_0 the fluid with F* + the guess's force, the
  // markers' U = J u_0): u, p and the markers' U with the force at the solution, and un = u
  // (mk.f back to F* + the guess's: nothing later reads it). respond(v, q):
  // v, q = the fluid's response to the markers' forces mk.f, and the markers' U = J v (the
  // step's interaction: (41), or the divergence-free pair). Returns the Krylov iterations, -1
  // if they did not reach tol within max_iter (or a residual is not finite).
  template <class Respond>
  int solve(ib_fibers<T>& fib, vec_field<T>& u, scalar_field<T>& p, vec_field<T>& un,
            Respond&& respond, timer& t) {
    marker_set<T>& mk = fib.lattice();  // its markers from o (this part's planes')
    const index_t o = fib.coupling_first();
    n_ = fib.coupling_size();
    planes(fib);
    resize();
    fib.coupling_guess_point(ptrs(z0_).data());
    const index_t n = n_;
#pragma omp parallel for schedule(static) num_threads(nt_)
    for (index_t m = 0; m < n; ++m)
      for (int c = 0; c < 3; ++c) {  // U_0, F, and r = X(Z0 + d) - (Z0 + d)
        const index_t i = c * n + m, q = o + m;
        const T x = c == 0 ? mk.x[q] : c == 1 ? mk.y[q] : mk.z[q];
        U_[i] = mk.u[c][q], f_[i] = mk.f[c][q], d_[i] = 0;
        r_[i] = x + dt_ * mk.u[c][q] - z0_[i];
      }
    its_ = 0, folded_ = false;
    if (probe) {  // the system for a test: b and A z (each a product, into scratch)
      const auto apply = [&](const std::vector<T>& z, std::vector<T>& out) {
        V_[1] = z;
        product(fib, 0, respond, t, &V_[1], &out);
      };
      probe(r_, apply);
    }
    const double b = norm(r_);
    const double stop = std::min(c_.tol * std::sqrt(3.0 * all_) / g_.n, c_.rtol * b);
    int status = 0;
    for (double rn = b;;) {
      if (!std::isfinite(rn) || (rn > stop && its_ >= c_.max_iter)) status = -1;
      if (status < 0 || rn <= stop) break;
      rn = cycle(fib, u, p, un, respond, t, stop);
    }
    if (!folded_) copy_un(u, un);
#pragma omp parallel for schedule(static) num_threads(nt_)
    for (index_t m = 0; m < n; ++m)
      for (int c = 0; c < 3; ++c) mk.u[c][o + m] = U_[c * n + m], mk.f[c][o + m] = f_[c * n + m];
    fib.coupling_done();
    if (status == 0 && c_.guess) fib.coupling_keep(cptrs(d_).data());
    t.lap(ph_krylov);
    return status < 0 ? -1 : its_;
  }
  // Called by each step before the solve with b (the right-hand side, marker order x y z) and
  // apply(z, out): out = (I - dt J A S W K) z (for a test against a direct solve).
  using apply_fn = std::function<void(const std::vector<T>&, std::vector<T>&)>;
  std::function<void(const std::vector<T>&, const apply_fn&)> probe;
  // The last step's correction Z - (Z0 + the guess), marker order x y z.
  const std::vector<T>& correction() const { return d_; }
  int iterations() const { return its_; }  // of the last step

 private:
  // One GMRES cycle from r_ (up to m_ products, fewer once |r| <= stop); folds its correction
  // into u, p, U, d and r_, and returns |r_|.
  template <class Respond>
  double cycle(ib_fibers<T>& fib, vec_field<T>& u, scalar_field<T>& p, vec_field<T>& un,
               Respond&& respond, timer& t, double stop) {
    const int m = std::min(m_, c_.max_iter - its_);
    std::vector<double> H((m + 1) * m, 0.0), cs(m), sn(m), g(m + 1, 0.0);
    const auto h = [&](int i, int j) -> double& { return H[i * m + j]; };
    g[0] = norm(r_);
    scale_to(V_[0], r_, 1 / g[0]);
    int k = 0;
    while (k < m) {
      product(fib, k, respond, t);  // V_{k+1} = (I - dt J A S W K) P^-1 V_k
      std::vector<T>& w = V_[k + 1];
      for (int i = 0; i <= k; ++i) h(i, k) = dot(w, V_[i]), axpy(w, -h(i, k), V_[i]);
      h(k + 1, k) = norm(w);
      if (h(k + 1, k) > 0) scale_to(w, w, 1 / h(k + 1, k));
      for (int i = 0; i < k; ++i) {  // the earlier rotations, then this column's
        const double a = h(i, k), c = h(i + 1, k);
        h(i, k) = cs[i] * a + sn[i] * c, h(i + 1, k) = -sn[i] * a + cs[i] * c;
      }
      const double a = h(k, k), c = h(k + 1, k), d = std::hypot(a, c);
      cs[k] = d > 0 ? a / d : 1, sn[k] = d > 0 ? c / d : 0;
      h(k, k) = d, h(k + 1, k) = 0;
      g[k + 1] = -sn[k] * g[k], g[k] *= cs[k];
      ++k, ++its_;
      t.lap(ph_krylov);
      if (!(std::abs(g[k]) > stop)) break;
    }
    std::vector<double> y(k);
    for (int i = k - 1; i >= 0; --i) {  // H y = g, upper triangular
      double s = g[i];
      for (int j = i + 1; j < k; ++j) s -= h(i, j) * y[j];
      y[i] = s / h(i, i);
    }
    fold_markers(y);  // first: whether this cycle is the last decides where u goes
    const double rn = norm(r_);
    fold(u, p, !(rn > stop) || its_ >= c_.max_iter ? &un : nullptr, y);
    t.lap(ph_krylov);
    return rn;
  }
  // The preconditioned direction Z_k = P^-1 V_k (V_k itself without a preconditioner).
  const std::vector<T>& direction(int k) const { return c_.beta > 0 ? Z_[k] : V_[k]; }
  // Column k: W_k = J A (dt/rho) S (W K Z_k), AV_k = Z_k - dt W_k (into V_{k+1}, then kept);
  // or (z, out given) out = z - dt J A S W K z.
  template <class Respond>
  void product(ib_fibers<T>& fib, int k, Respond&& respond, timer& t,
               const std::vector<T>* given = nullptr, std::vector<T>* out = nullptr) {
    marker_set<T>& mk = fib.lattice();
    const index_t o = fib.coupling_first();
    if (c_.beta > 0 && !given)
      fib.coupling_precondition(cptrs(V_[k]).data(), ptrs(Z_[k]).data(), c_.beta);
    const std::vector<T>& z = given ? *given : direction(k);
    T* f[3] = {mk.f[0].data(), mk.f[1].data(), mk.f[2].data()};
    fib.coupling_jacobian(cptrs(z).data(), f);
    t.lap(ph_krylov);
    if (int(v_.size()) == k) v_.emplace_back(g_), q_.emplace_back(g_);  // kept once made
    respond(v_[k], q_[k]);  // and the markers' U = J v_k
    const index_t n = n_;
    if (out) {
      out->resize(3 * n);
      for (index_t m = 0; m < n; ++m)
        for (int c = 0; c < 3; ++c) (*out)[c * n + m] = z[c * n + m] - dt_ * mk.u[c][o + m];
      return;
    }
#pragma omp parallel for schedule(static) num_threads(nt_)
    for (index_t m = 0; m < n; ++m)
      for (int c = 0; c < 3; ++c) {
        const index_t i = c * n + m;
        W_[k][i] = mk.u[c][o + m];
        AV_[k][i] = V_[k + 1][i] = z[i] - dt_ * mk.u[c][o + m];
      }
  }
  // u += sum y_j v_j, p += sum y_j q_j, and (the last cycle) un = u: the products' sweeps are
  // convected by u^n in un until then.
  void fold(vec_field<T>& u, scalar_field<T>& p, vec_field<T>* un, const std::vector<double>& y) {
    const int k = int(y.size());
    const index_t size = g_.size();
#pragma omp parallel for schedule(static) num_threads(nt_)
    for (index_t q = 0; q < size; ++q) {
      for (int c = 0; c < 3; ++c) {
        double s = u[c][q];
        for (int j = 0; j < k; ++j) s += y[j] * v_[j][c][q];
        u[c][q] = T(s);
        if (un) (*un)[c][q] = T(s);
      }
      double s = p.data()[q];
      for (int j = 0; j < k; ++j) s += y[j] * q_[j].data()[q];
      p.data()[q] = T(s);
    }
    folded_ = un != nullptr;
  }
  // U += sum y_j W_j, d += sum y_j Z_j, r -= sum y_j AV_j.
  void fold_markers(const std::vector<double>& y) {
    const int k = int(y.size());
    const index_t n = index_t(r_.size());
#pragma omp parallel for schedule(static) num_threads(nt_)
    for (index_t i = 0; i < n; ++i)
      for (int j = 0; j < k; ++j) {
        U_[i] += T(y[j]) * W_[j][i];
        d_[i] += T(y[j]) * direction(j)[i];
        r_[i] -= T(y[j]) * AV_[j][i];
      }
  }
  void copy_un(const vec_field<T>& u, vec_field<T>& un) const {  // no correction: un = u
    const index_t size = g_.size();
#pragma omp parallel for schedule(static) num_threads(nt_)
    for (index_t q = 0; q < size; ++q)
      for (int c = 0; c < 3; ++c) un[c][q] = u[c][q];
  }

  void resize() {
    const size_t n = size_t(3) * n_;
    for (auto* v : {&z0_, &r_, &U_, &f_, &d_}) v->resize(n);
    V_.resize(m_ + 1), AV_.resize(m_), W_.resize(m_), Z_.resize(c_.beta > 0 ? m_ : 0);
    for (auto* vs : {&V_, &AV_, &W_, &Z_})
      for (auto& v : *vs) v.resize(n);
  }
  std::array<T*, 3> ptrs(std::vector<T>& v) const {
    return {v.data(), v.data() + n_, v.data() + 2 * n_};
  }
  std::array<const T*, 3> cptrs(const std::vector<T>& v) const {
    return {v.data(), v.data() + n_, v.data() + 2 * n_};
  }
  // The markers of each plane index of this part's planes [k0, k1), from o, and every part's
  // count (the stopping rule's).
  void planes(ib_fibers<T>& fib) {
    const marker_sort& so = fib.lattice_sort();
    bounds_.resize(k1_ - k0_ + 1);
    for (int k = k0_; k <= k1_; ++k) bounds_[k - k0_] = so.plane_begin(k) - fib.coupling_first();
    all_ = parts_.sum_over(double(n_));
  }
  // Per component and plane index its markers' sum in marker order, then every part's in plane
  // order: the same bits for any threads and parts.
  double dot(const std::vector<T>& a, const std::vector<T>& b) const {
    const index_t n = n_;
    double s = 0;
    for (int c = 0; c < 3; ++c) {
      std::vector<double>& part = part_;
      part.assign(g_.n, 0.0);
#pragma omp parallel for schedule(static) num_threads(nt_)
      for (int k = k0_; k < k1_; ++k) {
        double t = 0;
        for (index_t q = c * n + bounds_[k - k0_]; q < c * n + bounds_[k - k0_ + 1]; ++q)
          t += double(a[q]) * b[q];
        part[k] = t;
      }
      parts_.plane_values(part);
      for (double v : part) s += v;
    }
    return s;
  }
  double norm(const std::vector<T>& a) const { return std::sqrt(dot(a, a)); }
  void axpy(std::vector<T>& y, double a, const std::vector<T>& x) const {
    const index_t n = index_t(y.size());
#pragma omp parallel for schedule(static) num_threads(nt_)
    for (index_t i = 0; i < n; ++i) y[i] += T(a) * x[i];
  }
  void scale_to(std::vector<T>& y, const std::vector<T>& x, double a) const {
    const index_t n = index_t(y.size());
#pragma omp parallel for schedule(static) num_threads(nt_)
    for (index_t i = 0; i < n; ++i) y[i] = T(a) * x[i];
  }

  implicit_config c_;
  grid_shape g_;
  T dt_;
  int nt_, m_, n_ = 0;
  std::vector<vec_field<T>> v_;        // the products' fluid fields (as many as a cycle used)
  std::vector<scalar_field<T>> q_;     // and pressures
  std::vector<T> z0_, r_, U_, f_, d_;  // Z0 + the guess, the residual, U, F, the correction
  std::vector<std::vector<T>> V_, AV_, W_, Z_;  // Krylov basis, products, J A S parts, P^-1 V
  mutable std::vector<double> part_;
  int its_ = 0;
  bool folded_ = false;  // un holds u (the last cycle's fold wrote it)
  partition<T>& parts_;
  int k0_, k1_;              // this part's planes
  std::vector<int> bounds_;  // the markers of plane k0_ + i: [bounds_[i], bounds_[i + 1])
  double all_ = 0;           // every part's markers (coupling_size)
};

}  // namespace ff
