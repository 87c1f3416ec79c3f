// The immersed-boundary time step of Peskin & McQueen (1989), Eqs. (44)-(54), on OpenMP threads,
// in either schedule: phases over the lattice (phases_step.hpp) or three passes over its planes
// (streamed.hpp), with the lattice in memory or in files (solver/store/). Both do the same
// arithmetic: the state is bitwise the same for any schedule and thread count. The step holds
// one part of the lattice (partition.hpp: all of it by default) and the fibers that part owns;
// what it reads and measures here is that part's, its sums taken over every part.
#pragma once
#include <malloc.h>
#include <omp.h>

#include <array>
#include <cmath>
#include <memory>
#include <vector>

#include "solver/scene/scene.hpp"
#include "solver/step/phases_step.hpp"
#include "solver/step/streamed.hpp"

namespace ff {

template <class T>
class ib_step {
 public:
  // parts: the lattice's partition this step is a part of (nullptr: the whole lattice).
  ib_step(const step_config& cfg, const std::vector<group_init>& init, const store_options& so = {},
          partition<T>* parts = nullptr)
      : cfg_(cfg),
        nt_(cfg.threads > 0 ? cfg.threads : omp_get_max_threads()),
        whole_(parts ? nullptr : std::make_unique<partition<T>>(cfg.n)),
        parts_(parts ? *parts : *whole_),
        fib_(cfg_, nt_, init, parts_) {
    for (const group_init& gi : init) {
      points_ += gi.nf * gi.np;
      f_size_ += 3 * std::size_t(padded(gi.nf)) * gi.np;  // f*, lanes padded
    }
    if (cfg.coupling == coupling_kind::implicit) f_size_ *= 2;  // and the corrections d
    fib_.set_time(0);  // contractile laws at t = 0 (frame 0, tensions before a step)
    if (parts_.parts() > 1 && (cfg.streamed || so.files))  // (refused before: ib_solver)
      throw std::logic_error("the streamed schedule holds the whole lattice, not a part");
    if (cfg.coupling == coupling_kind::implicit && (cfg.streamed || so.files))
      throw input_error(
          "coupling = \"implicit\" runs with the phases schedule only: drop --schedule streamed "
          "/ --central-memory");
    if (!cfg.sources.empty() && (cfg.streamed || so.files))
      throw input_error(
          "[[sources]] run with the phases schedule only: drop --schedule streamed / "
          "--central-memory");
    if (cfg.streamed || so.files)
      st_ = std::make_unique<streamed_step<T>>(cfg, nt_, so);
    else {
      const std::size_t before = heap_bytes();
      find_followed(cfg_.sources, init);
      ph_ = std::make_unique<phases_step<T>>(cfg_, nt_, parts_);
      lattice_bytes_ = heap_bytes() - before;
      place_sources();
    }
  }
  static int padded(int nf) { return (nf + lane_pad - 1) / lane_pad * lane_pad; }
  // The bytes the phases step allocated for the lattice (its arrays, spectrum, buffers, plans),
  // as the heap counts them when it was made (0 for the streamed step).
  std::size_t lattice_bytes() const { return lattice_bytes_; }

  // One step (44)-(54). Returns the Newton iterations (max over fibers), -1 if Newton failed,
  // -2 if the implicit coupling did not converge.
  int step() {
    timer t{phase_seconds};
    fib_.set_time(double(steps_ + 1) * cfg_.dt);                  // the laws and anchors at t^{n+1}
    if (ph_) ph_->set_source_time(double(steps_ + 1) * cfg_.dt);  // and the sources
    ++steps_;
    return ph_ ? ph_->step(fib_, t) : st_->step(fib_, t);
  }
  // [[sources]] and their loads' state (nullptr: none; the phases schedule only).
  lattice_sources<T>* sources() { return ph_ ? ph_->sources() : nullptr; }
  // The sources' power (lattice_sources::power) in the state's u and the fluid's pressure (none
  // before a step has made it); a collective call when the lattice has several parts.
  double source_power() {
    const T* p = pressure_known() ? pressure() : nullptr;
    return sources()->power(p, velocity(),
                            [&](std::vector<double>& v) { return ph_->plane_sum(v); });
  }
  // Steps done (the time of the state is steps * dt): a restart sets it.
  long steps() const { return steps_; }
  void set_steps(long n) {
    steps_ = n;
    fib_.set_time(double(n) * cfg_.dt);
  }

  // Seconds spent in each phase since construction (or the last reset).
  std::array<double, ph_count> phase_seconds{};
  // The operations the steps applied since construction (per step: divide by the steps run).
  op_counts operations() const { return ph_ ? ph_->ops : st_->ops; }

  const grid_shape& shape() const { return ph_ ? ph_->shape() : st_->shape(); }
  T h() const { return T(1) / cfg_.n; }
  T dt() const { return T(cfg_.dt); }
  int threads() const { return nt_; }
  const step_config& config() const { return cfg_; }
  partition<T>& parts() const { return parts_; }
  // The implicit coupling's solver (nullptr: the paper's coupling).
  implicit_coupling<T>* coupling() { return ph_ ? ph_->coupling() : nullptr; }
  // The implicit coupling's Krylov iterations in the last step (0 with the paper's coupling).
  int krylov_iterations() const {
    return ph_ && ph_->coupling() ? ph_->coupling()->iterations() : 0;
  }
  bool streamed() const { return bool(st_); }
  plane_store* store() { return st_ ? &st_->store() : nullptr; }
  // The bytes the lattice's arrays and the step's buffers hold in memory.
  std::size_t central_bytes() const {
    if (st_) return st_->central_bytes();
    return std::size_t(9) * shape().size() * sizeof(T) + ph_->spectrum_bytes();
  }

  // The volume flux sum u_normal h^2 through lattice plane `index` of that normal (0, 1, 2: x,
  // y, z) over the nodes whose other two coordinates (in order) lie in window = [a0, a1) x [b0,
  // b1): per plane k in node order, then the planes in order (the same bits for any thread
  // count, schedule and partition). A collective call when the lattice has several parts.
  double flux(int normal, int index, const double* window) {
    const grid_shape& g = shape();
    int lo[3], hi[3];  // node ranges of i, j, k
    for (int c = 0, w = 0; c < 3; ++c) {
      if (c == normal) {
        lo[c] = hi[c] = index;
        continue;
      }
      // the nodes i h in [a0, a1): adjacent windows share none
      lo[c] = std::max(0, int(std::ceil(window[w] * g.n - 1e-9)));
      hi[c] = std::min(g.n - 1, int(std::ceil(window[w + 1] * g.n - 1e-9)) - 1);
      w += 2;
    }
    std::vector<T>& b = flux_plane_;  // kept: a diagnostics row each step allocates nothing
    b.resize(g.sz);
    flux_sums_.assign(g.n, 0.0);
    for (int k = std::max(lo[2], parts_.k0()); k <= std::min(hi[2], parts_.k1() - 1); ++k) {
      read_local_plane(normal, k, b.data());
      double s = 0;
      for (int j = lo[1]; j <= hi[1]; ++j)
        for (int i = lo[0]; i <= hi[0]; ++i) s += b[size_t(g.sy) * j + i];
      flux_sums_[k] = s;
    }
    parts_.plane_values(flux_sums_);
    double s = 0;
    for (double v : flux_sums_) s += v;
    return s * double(h()) * double(h());
  }
  // max |D.u| over the lattice.
  double max_divergence() {
    planes(false);
    double m = 0;
    for (double v : max_) m = std::max(m, v);
    return m;
  }
  // Kinetic energy 1/2 rho sum |u|^2 h^3 and max |u| (per plane, then plane by plane in order:
  // the same for any thread count and schedule).
  void energy(double& ke, double& umax) {
    planes(true);
    double s = 0, m = 0;
    for (int k = 0; k < shape().n; ++k) s += sum_[k], m = std::max(m, max_[k]);
    ke = 0.5 * cfg_.rho * s * double(h()) * h() * h();
    umax = std::sqrt(m);
  }
  // The viscous dissipation rate of the scheme's own operator, mu sum |grad_h u|^2 h^3 with
  // the forward differences (u(x + h e) - u(x)) / h of each axis: minus the rate of change of the
  // kinetic energy by the viscous term mu L_h u (the 7-point Laplacian, summed by parts on the
  // periodic lattice). Per plane in node order, then the planes in order; a collective call when
  // the lattice has several parts (the ghost planes above).
  double dissipation() {
    refresh_ghosts();
    const grid_shape& g = shape();
    diss_planes_.assign(g.n, 0.0);
    std::vector<T>& b = diss_buf_;
    b.resize(6 * g.sz);
    for (int k = parts_.k0(); k < parts_.k1(); ++k) {
      for (int c = 0; c < 3; ++c)
        read_local_plane(c, k, b.data() + c * g.sz),
            read_local_plane(c, wrap(k + 1, g.n), b.data() + (3 + c) * g.sz);
      double s = 0;
      for (int c = 0; c < 3; ++c) {
        const T *p = b.data() + c * g.sz, *up = b.data() + (3 + c) * g.sz;
        for (int j = 0; j < g.n; ++j) {
          const T *row = p + g.sy * j, *next = p + g.sy * ((j + 1) % g.n), *above = up + g.sy * j;
          for (int i = 0; i < g.n; ++i) {
            const double dx = double(row[(i + 1) % g.n]) - row[i], dy = double(next[i]) - row[i],
                         dz = double(above[i]) - row[i];
            s += dx * dx + dy * dy + dz * dz;
          }
        }
      }
      diss_planes_[k] = s;
    }
    parts_.plane_values(diss_planes_);
    double s = 0;
    for (double v : diss_planes_) s += v;
    return cfg_.mu * s * double(h());  // (grad = difference / h: h^3 / h^2)
  }
  // What the next step must leave measured or kept besides the state: the streamed step finds
  // the energy and max |D.u| in its pass, and keeps the pressure, only when asked (each costs
  // a little); the phases step keeps the pressure and measures on demand.
  void want(bool energy, bool divergence, bool pressure) {
    if (st_) st_->want(energy, divergence, pressure);
  }

  // The fiber groups this part owns (every group in one part), their positions X^n brought up
  // to date from the markers.
  const std::vector<fiber_group<T>>& own_fibers() { return fib_.markers().fibers(); }
  const fiber_share& shares() const { return fib_.shares(); }

  // Plane k (c = 3: the pressure) of this part's arrays: its own planes and the ghost planes
  // (1 below, 2 above; current after refresh_ghosts()); any plane of a streamed step.
  void read_local_plane(int c, int k, T* out) {
    if (st_) return st_->read_plane(c, k, out);
    const T* src = (c < 3 ? ph_->u[c] : ph_->physical_pressure(fib_).data()) + shape().slot(k);
    std::copy(src, src + shape().sz, out);
  }
  void refresh_ghosts() {
    if (ph_) ph_->refresh_ghosts();
  }
  // Whether this part holds plane k (its own planes; every plane of the whole lattice).
  bool holds(int k) const { return parts_.holds(k); }
  // The velocity's arrays themselves, to set or read (not for a store in files). Call
  // velocity_changed() after setting it.
  vec_view<T> velocity() { return ph_ ? view(ph_->u) : st_->velocity(); }
  // The pressure's array in place (the phases schedule keeps it; nullptr for the streamed one).
  // (The fluid's: with the divergence-free pair, phases_step::physical_pressure, a collective
  // call when the lattice has several parts.)
  const T* pressure() { return ph_ ? ph_->physical_pressure(fib_).data() : nullptr; }
  void velocity_changed() { ph_ ? ph_->velocity_changed() : st_->velocity_changed(); }
  // Whether pressure() is the state's: the projection of the step that made it. Not before the
  // first step, nor after a restore (a checkpoint holds u and X, not p): outputs of p say NaN.
  bool pressure_known() const { return ph_ && ph_->pressure_current(); }

  // This part's state between steps (u^n and the markers'), saved and restored bit for bit.
  // velocity = false keeps the markers only: the streamed step can still undo one step (its
  // READ and WRITE copies), so u^n need not be copied (the last good state of a run).
  struct state {
    std::vector<T> u[3];  // the padded lattice arrays, plane after plane (empty: not saved)
    marker_state<T> markers;
    source_state sources;  // the loads' (windkessels')
    long stamp = 0;        // the streamed step's steps_done() when saved
    long steps = 0;
  };
  void save_state(state& s, bool velocity = true) {
    const grid_shape& g = shape();
    for (int c = 0; c < 3; ++c) {
      s.u[c].clear();
      if (!velocity && st_) continue;
      if (ph_) {  // the arrays as they are (this part's planes)
        s.u[c].assign(ph_->u[c], ph_->u[c] + g.size());
        continue;
      }
      s.u[c].resize(g.size());
      for (int k = 0; k < g.n; ++k) st_->read_plane(c, k, s.u[c].data() + k * g.sz);
    }
    fib_.markers().save(s.markers);
    if (sources()) s.sources = sources()->state();
    if (st_) s.stamp = st_->steps_done();
    s.steps = steps_;
  }
  void restore_state(const state& s) {
    const grid_shape& g = shape();
    if (s.u[0].empty()) {  // the streamed step, at most one step later
      if (st_->steps_done() == s.stamp + 1) st_->undo_step();
      if (st_->steps_done() != s.stamp) throw std::logic_error("restore_state: u^n is gone");
    } else if (ph_)
      for (int c = 0; c < 3; ++c) std::copy(s.u[c].begin(), s.u[c].end(), ph_->u[c]);
    else
      for (int c = 0; c < 3; ++c)
        for (int k = 0; k < g.n; ++k) set_plane(c, k, s.u[c].data() + k * g.sz);
    if (st_) st_->store().flush();
    fib_.markers().restore(s.markers);
    if (sources()) sources()->set_state(s.sources);
    set_steps(s.steps);
    velocity_changed();
  }
  // Plane k of velocity component c from in (shape().sz values); call velocity_changed() after.
  // A plane this part does not hold is ignored.
  void set_plane(int c, int k, const T* in) {
    if (st_) return st_->write_plane(c, k, in);
    if (!holds(k)) return;
    std::copy(in, in + shape().sz, ph_->u[c] + shape().slot(k));
  }
  // The owned markers' state alone (every point in one part), and its restore.
  void save_own_markers(marker_state<T>& m) { fib_.markers().save(m); }
  void restore_own_markers(const marker_state<T>& m) {
    if (st_) st_->store().flush();
    fib_.markers().restore(m);
    velocity_changed();
  }
  // The sources that follow a fiber point at its X^n (a step moves them there before it
  // projects): at construction and after restore_own_markers, until the loads' state (which has
  // their last supports) is restored. Collective when the lattice has several parts.
  void place_sources() {
    if (ph_ && sources() && sources()->moving()) ph_->move_sources(fib_);
  }
  size_t marker_f_size() const { return f_size_; }  // of every point, in every part
  // The fiber points this part owns (Newton, the update), and the markers it holds for the
  // lattice (interpolation and spreading in its planes).
  int owned_points() const { return fib_.markers().points(); }
  int lattice_markers() const { return fib_.lattice_markers(); }
  int points() const { return points_; }  // every part's
  bool corrections() const { return fib_.corrections(); }

 protected:
  ib_fibers<T>& fibers_of_step() { return fib_; }

 private:
  void planes(bool energy) {
    if (ph_)
      energy ? ph_->energy_planes(sum_, max_) : ph_->divergence_planes(sum_, max_);
    else
      energy ? st_->energy_planes(sum_, max_) : st_->divergence_planes(sum_, max_);
  }
  step_config cfg_;
  int nt_;
  long steps_ = 0;
  std::unique_ptr<partition<T>> whole_;  // the whole lattice, when no partition is given
  partition<T>& parts_;
  ib_fibers<T> fib_;
  std::unique_ptr<phases_step<T>> ph_;
  std::unique_ptr<streamed_step<T>> st_;
  std::vector<double> sum_, max_, flux_sums_, diss_planes_;
  std::vector<T> diss_buf_;
  std::vector<T> flux_plane_;
  int points_ = 0;  // every part's
  std::size_t f_size_ = 0;
  std::size_t lattice_bytes_ = 0;
  static std::size_t heap_bytes() {  // in use: small blocks and mmapped ones (the arrays)
    const struct mallinfo2 m = mallinfo2();
    return m.uordblks + m.hblkhd;
  }
};

}  // namespace ff
