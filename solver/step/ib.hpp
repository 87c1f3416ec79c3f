// The immersed-boundary time step of Peskin & McQueen (1989), Eqs. (44)-(54), on OpenMP threads,
// in either schedule: phases over the whole lattice (phases_step.hpp) or three passes over its
// planes (streamed.hpp), with the lattice in memory or in files (solver/store/). Both do the
// same arithmetic: the state is bitwise the same for any schedule and thread count.
#pragma once
#include <malloc.h>
#include <omp.h>

#include <array>
#include <memory>
#include <vector>

#include "solver/dist/fiber_outputs.hpp"
#include "solver/scene/scene.hpp"
#include "solver/step/phases_step.hpp"
#include "solver/step/streamed.hpp"

namespace ff {

template <class T>
class ib_solver {
 public:
  ib_solver(const step_config& cfg, const std::vector<group_init>& init,
            const store_options& so = {})
      : cfg_(cfg),
        nt_(cfg.threads > 0 ? cfg.threads : omp_get_max_threads()),
        fib_(cfg_, nt_, init) {
    for (const group_init& gi : init) {  // the groups' shapes (MPI: for the fibers' outputs)
      shapes_.emplace_back();
      shapes_.back().nf = gi.nf, shapes_.back().np = gi.np;
      points_ += gi.nf * gi.np;
      f_size_ += 3 * std::size_t(dist_detail::padded(gi.nf)) * gi.np;  // f*, lanes padded
    }
    if (cfg.coupling == coupling_kind::implicit) f_size_ *= 2;  // and the corrections d
    fib_.set_time(0);  // contractile laws at t = 0 (frame 0, tensions before a step)
    if (cfg.mpi && cfg.mpi->size() > 1) {
      if (cfg.streamed || so.files)
        throw input_error(
            "the streamed schedule (and --central-memory) runs in one process: "
            "run it without mpirun, or drop --schedule streamed");
    }
    if (cfg.coupling == coupling_kind::implicit && (cfg.streamed || so.files))
      throw input_error(
          "coupling = \"implicit\" runs with the phases schedule only: drop --schedule streamed "
          "/ --central-memory");
    if (cfg.streamed || so.files)
      st_ = std::make_unique<streamed_step<T>>(cfg, nt_, so);
    else {
      const std::size_t before = heap_bytes();
      ph_ = std::make_unique<phases_step<T>>(cfg, nt_);
      lattice_bytes_ = heap_bytes() - before;
    }
  }
  // The bytes the phases step allocated for the lattice (its arrays, spectrum, buffers, plans),
  // as the heap counts them when it was made (0 for the streamed step).
  std::size_t lattice_bytes() const { return lattice_bytes_; }

  // One step (44)-(54). Returns the Newton iterations (max over fibers), -1 if Newton failed,
  // -2 if the implicit coupling did not converge.
  int step() {
    timer t{phase_seconds};
    fib_.set_time(double(steps_ + 1) * cfg_.dt);  // the laws and anchors at t^{n+1}
    ++steps_;
    return ph_ ? ph_->step(fib_, t) : st_->step(fib_, t);
  }
  // Steps done (the time of the state is steps * dt): a restart sets it.
  long steps() const { return steps_; }
  void set_steps(long n) {
    steps_ = n;
    fib_.set_time(double(n) * cfg_.dt);
  }

  // Seconds spent in each phase since construction (or the last reset).
  std::array<double, ph_count> phase_seconds{};

  const grid_shape& shape() const { return ph_ ? ph_->shape() : st_->shape(); }
  T h() const { return T(1) / cfg_.n; }
  T dt() const { return T(cfg_.dt); }
  int threads() const { return nt_; }
  // The implicit coupling's solver (nullptr: the paper's coupling).
  implicit_coupling<T>* coupling() { return ph_ ? ph_->coupling() : nullptr; }
  // The implicit coupling's Krylov iterations in the last step (0 with the paper's coupling).
  int krylov_iterations() const {
    return ph_ && ph_->coupling() ? ph_->coupling()->iterations() : 0;
  }
  bool streamed() const { return bool(st_); }
  // The MPI ranks the lattice is split over (1: one process).
  int ranks() const { return ph_ && ph_->mpi() ? ph_->mpi()->size() : 1; }
  slabs* mpi() const { return fib_.mpi(); }
  // fn() with the whole lattice readable (read_plane, each_plane) on rank 0: under MPI the
  // other ranks serve their planes meanwhile (one plane moves at a time: no rank gathers the
  // lattice) and skip fn. A collective call: every rank makes it. One process: fn().
  template <class F>
  void with_planes(F&& fn) {
    slabs* w = mpi();
    if (!w) return fn();
    gather_fibers(true);
    if (w->rank() != 0) {
      const T* f[4] = {ph_->u[0], ph_->u[1], ph_->u[2], ph_->physical_pressure(fib_).data()};
      return w->serve_planes(shape(), f, 4);
    }
    serving_ = true;
    struct done {
      ib_solver* s;
      ~done() { s->serving_ = false, s->mpi()->end_serving(); }
    } d{this};
    fn();
  }
  plane_store* store() { return st_ ? &st_->store() : nullptr; }
  // The bytes the lattice's arrays and the step's buffers hold in memory.
  std::size_t central_bytes() const {
    if (st_) return st_->central_bytes();
    return std::size_t(9) * shape().size() * sizeof(T) + ph_->spectrum_bytes();
  }

  // The volume flux sum u_normal h^2 through lattice plane `index` of that normal (0, 1, 2: x,
  // y, z) over the nodes whose other two coordinates (in order) lie in window = [a0, a1) x [b0,
  // b1), summed in one fixed order (any thread count and schedule gives the same bits).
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
    double s = 0;
    with_planes([&] {
      for (int k = lo[2]; k <= hi[2]; ++k) {
        read_plane(normal, k, b.data());
        for (int j = lo[1]; j <= hi[1]; ++j)
          for (int i = lo[0]; i <= hi[0]; ++i) s += b[size_t(g.sy) * j + i];
      }
    });
    if (slabs* w = mpi()) w->broadcast(s);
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
  // What the next step must leave measured or kept besides the state: the streamed step finds
  // the energy and max |D.u| in its pass, and keeps the pressure, only when asked (each costs
  // a little); the phases step keeps the pressure and measures on demand.
  void want(bool energy, bool divergence, bool pressure) {
    if (st_) st_->want(energy, divergence, pressure);
  }

  // The fiber groups, their positions X^n brought up to date from the markers. Under MPI: on
  // rank 0 every group as the last gather_fibers() left it (with_planes makes one), elsewhere
  // this rank's own fibers.
  const std::vector<fiber_group<T>>& fibers() {
    if (mpi() && mpi()->rank() == 0) return fib_.whole();
    return fib_.markers().fibers();
  }
  // Under MPI: every rank's fibers to rank 0 (X, and with_f the forces f*). Collective.
  void gather_fibers(bool with_f) {
    if (mpi()) gather_to_root(fib_, shapes_, with_f);
  }

  // Plane k of velocity component c (c = 3: the pressure) into out (shape().sz values). Under
  // MPI: a plane this rank owns, or any plane on rank 0 inside with_planes.
  void read_plane(int c, int k, T* out) {
    if (st_) return st_->read_plane(c, k, out);
    const grid_shape& g = shape();
    if (slabs* w = mpi(); w && w->owner(k) != w->rank()) {
      if (!serving_) throw std::logic_error("read_plane of another rank's plane");
      return w->fetch_plane(c, k, out, g.sz);
    }
    const T* src = (c < 3 ? ph_->u[c] : ph_->physical_pressure(fib_).data()) + g.slot(k);
    std::copy(src, src + g.sz, out);
  }
  // Plane k (c = 3: the pressure) of this process's arrays: under MPI its own planes and the
  // ghost planes (1 below, 2 above; current after refresh_ghosts()).
  void read_local_plane(int c, int k, T* out) {
    if (!ph_) return read_plane(c, k, out);
    const T* src = (c < 3 ? ph_->u[c] : ph_->physical_pressure(fib_).data()) + shape().slot(k);
    std::copy(src, src + shape().sz, out);
  }
  void refresh_ghosts() {
    if (ph_) ph_->refresh_ghosts();
  }
  // The fibers this process owns (all in one process), and whether rank r owns any.
  const std::vector<fiber_group<T>>& own_fibers() { return fib_.markers().fibers(); }
  bool owns_fibers(int r) const { return !mpi() || !fib_.shares().of[r].empty(); }
  // Whether this process holds plane k (always, but for an MPI rank: its own planes).
  bool holds(int k) const {
    const slabs* w = mpi();
    return !w || w->owner(k) == w->rank();
  }
  // fn(k, q) for each plane k of the state in turn, q[c] its velocity components and q[3] its
  // pressure (shape().sz values each, addressed i + sy j).
  template <class F>
  void each_plane(F&& fn) {
    const grid_shape& g = shape();
    std::vector<T> b(4 * g.sz);
    const T* q[4] = {b.data(), b.data() + g.sz, b.data() + 2 * g.sz, b.data() + 3 * g.sz};
    for (int k = 0; k < g.n; ++k) {
      for (int c = 0; c < 4; ++c) read_plane(c, k, b.data() + c * g.sz);
      fn(k, q);
    }
  }
  // The velocity's arrays themselves, to set or read (not for a store in files). Call
  // velocity_changed() after setting it.
  vec_view<T> velocity() { return ph_ ? view(ph_->u) : st_->velocity(); }
  // The pressure's array in place (the phases schedule keeps it; nullptr for the streamed one).
  // (The fluid's: with the divergence-free pair, phases_step::physical_pressure.)
  const T* pressure() { return ph_ ? ph_->physical_pressure(fib_).data() : nullptr; }
  void velocity_changed() { ph_ ? ph_->velocity_changed() : st_->velocity_changed(); }

  // The whole state between steps (u^n and the markers'), saved and restored bit for bit.
  // velocity = false keeps the markers only: the streamed step can still undo one step (its
  // READ and WRITE copies), so u^n need not be copied (the last good state of a run).
  struct state {
    std::vector<T> u[3];  // the padded lattice arrays, plane after plane (empty: not saved)
    marker_state<T> markers;
    long stamp = 0;  // the streamed step's steps_done() when saved
    long steps = 0;
  };
  void save_state(state& s, bool velocity = true) {
    const grid_shape& g = shape();
    for (int c = 0; c < 3; ++c) {
      s.u[c].clear();
      if (!velocity && st_) continue;
      if (ph_) {  // the arrays as they are (under MPI: this rank's slab)
        s.u[c].assign(ph_->u[c], ph_->u[c] + g.size());
        continue;
      }
      s.u[c].resize(g.size());
      for (int k = 0; k < g.n; ++k) read_plane(c, k, s.u[c].data() + k * g.sz);
    }
    fib_.markers().save(s.markers);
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
    set_steps(s.steps);
    velocity_changed();
  }
  // Plane k of velocity component c from in (shape().sz values); call velocity_changed() after.
  // Under MPI: a plane this rank owns (others are ignored).
  void set_plane(int c, int k, const T* in) {
    if (st_) return st_->write_plane(c, k, in);
    if (!holds(k)) return;
    std::copy(in, in + shape().sz, ph_->u[c] + shape().slot(k));
  }
  // The markers' state alone (a checkpoint's: every point; under MPI rank 0's, inside
  // with_planes, and every rank restores its own points).
  void save_markers(marker_state<T>& m) { mpi() ? save_whole(fib_, m) : fib_.markers().save(m); }
  void restore_markers(const marker_state<T>& m) {
    if (st_) st_->store().flush();
    mpi() ? restore_own(fib_, shapes_, m) : fib_.markers().restore(m);
    velocity_changed();
  }
  size_t marker_f_size() const { return f_size_; }  // of every point, on every rank
  // The fiber points this process owns (Newton, the update), and the markers it holds for the
  // lattice (interpolation and spreading in its planes): under MPI its share; else all.
  int owned_points() const { return fib_.markers().points(); }
  int lattice_markers() const { return fib_.lattice_markers(); }
  int points() const { return points_; }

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
  ib_fibers<T> fib_;
  std::unique_ptr<phases_step<T>> ph_;
  std::unique_ptr<streamed_step<T>> st_;
  std::vector<double> sum_, max_;
  std::vector<T> flux_plane_;
  bool serving_ = false;            // rank 0 inside with_planes
  std::vector<group_init> shapes_;  // the groups' fibers and points (nf, np)
  int points_ = 0;                  // every rank's
  std::size_t f_size_ = 0;
  std::size_t lattice_bytes_ = 0;
  static std::size_t heap_bytes() {  // in use: small blocks and mmapped ones (the arrays)
    const struct mallinfo2 m = mallinfo2();
    return m.uordblks + m.hblkhd;
  }
};

}  // namespace ff
