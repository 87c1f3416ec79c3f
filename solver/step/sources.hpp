// [[sources]] on the phases schedule's lattice. Per unit strength s_j = delta_h(x - X_j) minus
// delta_h(x - R_j) at its return, or minus a uniform sink 1 / V for a lone source (each parity
// sub-lattice's sum of s_j is then 0, as D.u's is: the Poisson solve's null modes get none), the
// projection's pressure response q_j, L q_j = -(rho/dt) s_j, and A_ij = <delta_i, q_j>, the
// pressure source i sees per unit Q_j (delta_i less its return's with reference = "return"). Each
// step the strengths are solved with the projection: q* (no source) gives b_i = <delta_i, q*>, the
// loads Q_i = (p0_i - b_i - A_i. Q) / R_i (a valve's forward flow only), then p = q* + sum Q_j q_j
// and D.u^{n+1} = sum Q_j s_j exactly.
#pragma once
#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include "kernels/delta.hpp"
#include "layout/grid.hpp"
#include "solver/scene/scene.hpp"
#include "solver/step/source_support.hpp"

namespace ff {

// The loads' state between steps: each source's last Q, each windkessel's P (0 without one),
// and (as a checkpoint holds it) the supports' centres, x y z per source (a follower's: its last).
struct source_state {
  std::vector<double> q, wk;
  std::vector<double> at;
};

template <class T>
class lattice_sources {
 public:
  // Sums over plane values in plane order, every part alike (partition::plane_values).
  using plane_sum = std::function<double(std::vector<double>&)>;

  // carried: rho where the flow carries its kinetic energy in and out (with convection), 0
  // where it does not (the unsteady Stokes equations): power()'s rho |u|^2 / 2. a: the sweeps'
  // mu dt / (rho h^2), (50): power()'s S^-1 p.
  lattice_sources(const std::vector<source_spec>& s, const grid_shape& g, int lo, int hi,
                  double carried, double a, double dt)
      : spec_(s), g_(g), lo_(lo), hi_(hi), carried_(carried), sweep_a_(a), dt_(dt), h_(1.0 / g.n) {
    for (const source_spec& x : s) {
      const int m = std::max(1, int(std::lround(x.radius / (2 * h_))));
      m_.push_back(m), stale_.push_back(1);
      half_.push_back(2 * m * h_);
      at_.push_back(make_support(x.position, h_, g.n, m));
      back_.push_back(x.paired ? make_support(x.return_position, h_, g.n, m) : source_support{});
      state_.q.push_back(0), state_.wk.push_back(x.windkessel_pressure);
    }
  }
  std::size_t size() const { return spec_.size(); }
  // The unit responses and A are current (none stale: every source's support where it is).
  bool ready() const {
    return !q_.empty() && std::find(stale_.begin(), stale_.end(), 1) == stale_.end();
  }
  // Whether a source follows a fiber point (source_spec::follow).
  bool moving() const {
    for (const auto& s : spec_)
      if (s.moves()) return true;
    return false;
  }
  // Source j at x (a following source, each step at its point's X^n): its support there, its
  // unit response made again at the next projection; none when x is its position to the bit
  // (the same support gives the same response).
  void move(std::size_t j, const double* x) {
    const double* at = spec_[j].position;
    if (at[0] == x[0] && at[1] == x[1] && at[2] == x[2]) return;
    for (int c = 0; c < 3; ++c) spec_[j].position[c] = x[c];
    at_[j] = make_support(x, h_, g_.n, m_[j]), stale_[j] = 1;
  }
  const std::vector<double>& strengths() const { return state_.q; }  // the last step's Q
  source_state state() const {
    source_state s{state_.q, state_.wk, {}};
    for (const source_spec& x : spec_) s.at.insert(s.at.end(), x.position, x.position + 3);
    return s;
  }
  // The loads' state, and the followers' supports where s has them (none: where they are; a
  // fixed source stays at its scene's position).
  void set_state(const source_state& s) {
    state_.q = s.q, state_.wk = s.wk;
    if (s.at.size() == 3 * size())
      for (std::size_t j = 0; j < size(); ++j)
        if (spec_[j].moves()) move(j, &s.at[3 * j]);
  }
  const std::vector<source_spec>& specs() const { return spec_; }

  // out += scale * sum_j Q_j s_j (Q: the strengths, or a unit j) on planes [k0, k1), each node
  // its sources in order.
  void add(const std::vector<double>& Q, double scale, T* out, int k0, int k1) const {
    const double c = scale / (h_ * h_ * h_);
    for (std::size_t j = 0; j < size(); ++j) {
      if (Q[j] == 0) continue;
      for (int side = 0; side < 2; ++side) {
        const source_support& sp = side ? back_[j] : at_[j];
        const double sq = side ? -c * Q[j] : c * Q[j];
        for (std::size_t e = 0; e < sp.w.size(); ++e)
          if (sp.k[e] >= k0 && sp.k[e] < k1)
            out[g_.at(sp.i[e], sp.j[e], sp.k[e])] += T(sq * sp.w[e]);
      }
      if (spec_[j].paired) continue;  // a lone source's rate leaves by a uniform sink
      const T sink = T(-c * Q[j] / (double(g_.n) * g_.n * g_.n));
      for (int k = k0; k < k1; ++k)
        for (int y = 0; y < g_.n; ++y)
          for (int x = 0; x < g_.n; ++x) out[g_.at(x, y, k)] += sink;
    }
  }
  std::vector<double> unit(std::size_t j) const {
    std::vector<double> e(size(), 0.0);
    e[j] = 1;
    return e;
  }
  // <delta_i, f> = sum w f over source i's support (at its position), less <delta_R_i, f> over
  // its return's with reference = "return" (source_spec::against_return), in plane order: the
  // pressure at the source against the fluid its pair takes from or gives to, so the law is
  // the same when the roles swap; else against the box's mean, which the solves keep 0.
  double average(std::size_t i, const T* f, const plane_sum& sum) const {
    std::vector<double>& v = planes_;
    v.assign(g_.n, 0.0);
    for (int side = 0; side < 1 + int(spec_[i].against_return); ++side) {
      const source_support& sp = side ? back_[i] : at_[i];
      const double sg = side ? -1.0 : 1.0;
      for (std::size_t e = 0; e < sp.w.size(); ++e)
        if (sp.k[e] >= lo_ && sp.k[e] < hi_)
          v[sp.k[e]] += sg * sp.w[e] * double(f[g_.at(sp.i[e], sp.j[e], sp.k[e])]);
    }
    return sum(v);
  }
  // The sources' potential flow at x: sum_j Q_j (K(x - X_j) - K(x - R_j)) over the 27 images
  // nearest the box (a lone source's sink: uniform, none), K(r) = r / (4 pi max(|r|, a)^3), a
  // the support's half width (inside it, as a uniform ball's). Continuous and divergence-free
  // outside the supports, so the flux through a closed surface is the rate it encloses, exact
  // for a lone source: the divergence-free pair's fibers move with it besides the curl of the
  // potential (M sees no gradient).
  void flow(double x, double y, double z, double* v) const {
    const double p[3] = {x - std::floor(x), y - std::floor(y), z - std::floor(z)};
    for (std::size_t j = 0; j < size(); ++j) {
      if (state_.q[j] == 0) continue;
      for (int side = 0; side < 1 + int(spec_[j].paired); ++side) {
        const double* c = side ? spec_[j].return_position : spec_[j].position;
        const double q = (side ? -state_.q[j] : state_.q[j]) / (4 * M_PI);
        double r0[3];
        for (int e = 0; e < 3; ++e) r0[e] = p[e] - (c[e] - std::floor(c[e]));
        for (int sz = -1; sz <= 1; ++sz)
          for (int sy = -1; sy <= 1; ++sy)
            for (int sx = -1; sx <= 1; ++sx) {
              const double r[3] = {r0[0] - sx, r0[1] - sy, r0[2] - sz};
              const double d =
                  std::max(std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]), half_[j]);
              const double f = q / (d * d * d);
              for (int e = 0; e < 3; ++e) v[e] += f * r[e];
            }
      }
    }
  }
  // The unit responses q_j (respond(j, q_j): L q_j = -(rho/dt) s_j, this part's planes) and A.
  // Only the stale ones (every one at first); A whole.
  void setup(const std::function<void(std::size_t, scalar_field<T>&)>& respond,
             const plane_sum& sum) {
    while (q_.size() < size()) q_.emplace_back(g_);
    for (std::size_t j = 0; j < size(); ++j)
      if (stale_[j]) respond(j, q_[j]), stale_[j] = 0;
    a_.assign(size() * size(), 0.0);
    for (std::size_t i = 0; i < size(); ++i)
      for (std::size_t j = 0; j < size(); ++j) a_[i * size() + j] = average(i, q_[j].data(), sum);
  }
  // The step's strengths at time t from b_i = <delta_i, q*>, and the windkessels advanced.
  void solve(const std::vector<double>& b, double t);
  // q += sum Q_j q_j on planes [k0, k1).
  void add_pressure(T* q, int k0, int k1) const {
    for (std::size_t j = 0; j < size(); ++j)
      if (state_.q[j] != 0)
        for (index_t x = g_.slot(k0); x < g_.slot(k0) + (k1 - k0) * g_.sz; ++x)
          q[x] += T(state_.q[j]) * q_[j].v[x];
  }
  // The columns: the positive strengths' sum, the negative ones' (negated), the load pressure
  // (the first windkessel's P + R_p F, else the first reservoir's).
  double inflow() const;
  double outflow() const;
  // The loaded sources' flow against their forward direction (a valve's is none).
  double backflow() const {
    double s = 0;
    for (std::size_t i = 0; i < size(); ++i)
      if (spec_[i].loaded())
        s += std::max(spec_[i].has_windkessel() ? state_.q[i] : -state_.q[i], 0.0);
    return s;
  }
  double load_pressure(double t) const;
  // The sources' power, sum_j Q_j <delta_j - delta_R_j, S^-1 p + rho |u|^2 / 2> (a lone
  // source's uniform sink: minus the box's mean of p + rho |u|^2 / 2): the energy the fluid
  // gains at the sources per unit time, the pressure's work and the kinetic energy the flow
  // carries in (with convection only; negative: what the loads take). S^-1 p, S the sweeps'
  // viscous part (50), not p: the scheme's work, exact for the paper's interaction without
  // convection (the steady flow's sum s S^-1 p = (rho / dt) u.(S^-1 - I) u); p -> S^-1 p as
  // dt -> 0 (divfree: p + phi, S^-1 on phi too, which no sweep saw). p and u on this part's
  // planes and one ghost plane each side (p's: the projection's); p null when no step has made
  // it (a run's first row): 0 if every Q is 0 (a fresh start), else NaN (not known).
  double power(const T* p, const vec_view<T>& u, const plane_sum& sum) const;
  bool loaded() const {
    for (const auto& s : spec_)
      if (s.loaded()) return true;
    return false;
  }

 private:
  std::vector<source_spec> spec_;
  grid_shape g_;
  int lo_, hi_;
  double carried_, sweep_a_, dt_, h_;
  std::vector<source_support> at_, back_;
  std::vector<double> half_;            // the supports' half widths
  std::vector<int> m_;                  // their widening
  std::vector<char> stale_;             // a support moved since its response was made
  std::vector<scalar_field<T>> q_;      // the unit responses (this part's planes)
  std::vector<double> a_;               // A, row-major
  mutable std::vector<double> planes_;  // average's and power's plane sums (kept: no allocation)
  source_state state_;
};

// The loads' strengths: R_i Q_i + sum_j A_ij Q_j = p0_i - b_i over the loaded sources (the given
// ones' Q_j at t on the right), a valve closed (Q_i = 0) where its forward flow would be
// negative: the first set of closed valves (none first) whose solution is consistent. Then
// each windkessel's P^{n+1} = P e + R_d (1 - e) F, e = exp(-dt / (R_d C)), F = -Q_i (exact
// for F constant over the step; its R_p F and this R_d (1 - e) F are in R_i, so the solve is
// implicit in the load).
template <class T>
void lattice_sources<T>::solve(const std::vector<double>& b, double t) {
  const std::size_t m = size();
  std::vector<double> Q(m, 0.0), p0(m, 0.0), R(m, 0.0), e(m, 1.0), sign(m, 1.0);
  std::vector<std::size_t> ld;
  for (std::size_t i = 0; i < m; ++i) {
    const source_spec& s = spec_[i];
    if (!s.loaded()) {
      Q[i] = s.given(t);
      continue;
    }
    ld.push_back(i);
    R[i] = s.resistance;
    if (s.has_windkessel()) {
      e[i] = std::exp(-dt_ / (s.windkessel[2] * s.windkessel[1]));
      p0[i] = state_.wk[i] * e[i], R[i] += s.windkessel[0] + s.windkessel[2] * (1 - e[i]);
      sign[i] = -1;  // forward: into the load
    } else
      p0[i] = s.reservoir(t);
  }
  const std::size_t nl = ld.size();
  std::vector<double> rhs(nl), M(nl * nl), x(nl);
  for (std::size_t a = 0; a < nl; ++a) {
    rhs[a] = p0[ld[a]] - b[ld[a]];
    for (std::size_t j = 0; j < m; ++j)
      if (!spec_[j].loaded()) rhs[a] -= a_[ld[a] * m + j] * Q[j];
  }
  for (unsigned long closed = 0; closed < (1ul << nl); ++closed) {
    bool skip = false;
    for (std::size_t a = 0; a < nl; ++a) skip |= (closed >> a & 1) && !spec_[ld[a]].valve;
    if (skip) continue;
    for (std::size_t a = 0; a < nl; ++a) {  // closed rows: x_a = 0
      for (std::size_t c = 0; c < nl; ++c)
        M[a * nl + c] = closed >> a & 1   ? double(a == c)
                        : closed >> c & 1 ? 0.0
                                          : a_[ld[a] * m + ld[c]] + (a == c ? R[ld[a]] : 0.0);
      x[a] = closed >> a & 1 ? 0.0 : rhs[a];
    }
    if (!gauss(M, x, nl)) continue;
    bool ok = true;
    for (std::size_t a = 0; a < nl && ok; ++a) {
      const std::size_t i = ld[a];
      if (!spec_[i].valve) continue;
      if (!(closed >> a & 1)) {
        ok = sign[i] * x[a] >= 0;
        continue;
      }
      double drive = rhs[a];  // its forward pressure difference with the others' Q
      for (std::size_t c = 0; c < nl; ++c) drive -= a_[i * m + ld[c]] * x[c];
      ok = sign[i] * drive <= 0;
    }
    if (!ok && closed + 1 < (1ul << nl)) continue;
    for (std::size_t a = 0; a < nl; ++a) Q[ld[a]] = x[a];
    break;
  }
  for (std::size_t i = 0; i < m; ++i)
    if (spec_[i].has_windkessel())
      state_.wk[i] = state_.wk[i] * e[i] + spec_[i].windkessel[2] * (1 - e[i]) * -Q[i];
  state_.q = Q;
}

template <class T>
double lattice_sources<T>::inflow() const {
  double s = 0;
  for (double q : state_.q) s += std::max(q, 0.0);
  return s;
}
template <class T>
double lattice_sources<T>::outflow() const {
  double s = 0;
  for (double q : state_.q) s += std::max(-q, 0.0);
  return s;
}
template <class T>
double lattice_sources<T>::load_pressure(double t) const {
  for (std::size_t i = 0; i < size(); ++i)
    if (spec_[i].has_windkessel()) return state_.wk[i] + spec_[i].windkessel[0] * -state_.q[i];
  for (std::size_t i = 0; i < size(); ++i)
    if (spec_[i].loaded()) return spec_[i].reservoir(t);
  return NAN;
}

}  // namespace ff

#include "solver/step/source_power.hpp"  // (the definition of power)
