// The solver as a run sees it: the step (solver/step/ib.hpp) on this process's part of the
// lattice, and the whole lattice and every fiber readable for what a run writes. One process:
// the step's own. Under mpirun the lattice is split over the ranks as z-slabs (slab_partition):
// each rank steps its slab and its fibers, and these calls, collective, move only what an output
// asks for (a plane at a time to rank 0, the fibers' positions to rank 0).
#pragma once
#include <memory>
#include <stdexcept>
#include <vector>

#include "solver/ranks/fiber_outputs.hpp"
#include "solver/ranks/slab_partition.hpp"
#include "solver/ranks/slabs.hpp"
#include "solver/step/ib.hpp"

namespace ff {

namespace ranks_detail {
// The partition a solver steps on, made before the step (a base of ib_solver).
template <class T>
struct slab_part {
  std::unique_ptr<slab_partition<T>> part;
  slab_part(slabs* w, const step_config& cfg, const store_options& so) {
    if (!w || w->size() < 2) return;
    if (cfg.streamed || so.files)
      throw input_error(
          "the streamed schedule (and --central-memory) runs in one process: "
          "run it without mpirun, or drop --schedule streamed");
    const int nt = cfg.threads > 0 ? cfg.threads : omp_get_max_threads();
    if (w->single_threaded() && nt > 1)
      throw input_error(
          "MPI gives no thread support here (MPI_THREAD_FUNNELED): run with --threads 1");
    part = std::make_unique<slab_partition<T>>(*w, cfg.n);
  }
};
}  // namespace ranks_detail

template <class T>
class ib_solver : private ranks_detail::slab_part<T>, public ib_step<T> {
  using S = ib_step<T>;
  using P = ranks_detail::slab_part<T>;

 public:
  // ranks: the MPI ranks the lattice is split over (nullptr, or one rank: one process).
  ib_solver(const step_config& cfg, const std::vector<group_init>& init,
            const store_options& so = {}, slabs* ranks = nullptr)
      : P(ranks, cfg, so),
        S(on_ranks(cfg, P::part != nullptr), init, so, P::part.get()),
        w_(P::part ? ranks : nullptr) {
    for (const group_init& gi : init) {  // the groups' shapes, for the fibers' outputs
      shapes_.emplace_back();
      shapes_.back().nf = gi.nf, shapes_.back().np = gi.np;
      shapes_.back().wrap_shift = gi.wrap_shift, shapes_.back().closed = gi.closed;
      shapes_.back().entry = gi.entry, shapes_.back().ids = gi.ids;
    }
  }

  // A rank's step keeps the Poisson spectrum in u^n's arrays (memory is what limits a run there).
  static step_config on_ranks(step_config c, bool ranks) {
    c.spectrum_in_un = c.spectrum_in_un || ranks;
    return c;
  }
  // The MPI ranks the lattice is split over (nullptr: one process), and their count.
  slabs* mpi() const { return w_; }
  int ranks() const { return w_ ? w_->size() : 1; }

  // fn() with the whole lattice readable (read_plane, each_plane) on rank 0: under MPI the
  // other ranks serve their planes meanwhile (one plane moves at a time: no rank gathers the
  // lattice) and skip fn. A collective call: every rank makes it. One process: fn().
  template <class F>
  void with_planes(F&& fn) {
    if (!w_) return fn();
    const T* p = S::pressure();  // (collective: the divergence-free pair's is made on a read)
    if (w_->rank() != 0) {
      const vec_view<T> u = S::velocity();
      const T* f[4] = {u.c[0], u.c[1], u.c[2], p};
      return w_->serve_planes(S::shape(), f, 4);
    }
    serving_ = true;
    struct done {
      ib_solver* s;
      ~done() { s->serving_ = false, s->w_->end_serving(); }
    } d{this};
    fn();
  }
  // Plane k of velocity component c (c = 3: the pressure) into out (shape().sz values). Under
  // MPI: a plane this rank owns, or any plane on rank 0 inside with_planes.
  void read_plane(int c, int k, T* out) {
    if (w_ && !S::holds(k)) {
      if (!serving_) throw std::logic_error("read_plane of another rank's plane");
      return w_->fetch_plane(c, k, out, S::shape().sz);
    }
    S::read_local_plane(c, k, out);
  }
  // fn(k, q) for each plane k of the state in turn, q[c] its velocity components and q[3] its
  // pressure (shape().sz values each, addressed i + sy j).
  template <class F>
  void each_plane(F&& fn) {
    const grid_shape& g = S::shape();
    std::vector<T> b(4 * g.sz);
    const T* q[4] = {b.data(), b.data() + g.sz, b.data() + 2 * g.sz, b.data() + 3 * g.sz};
    for (int k = 0; k < g.n; ++k) {
      for (int c = 0; c < 4; ++c) read_plane(c, k, b.data() + c * g.sz);
      fn(k, q);
    }
  }

  // fn(k, q) as each_plane for each plane k this rank holds (every plane in one process). A
  // collective call under MPI (the divergence-free pair's pressure is made on a read).
  template <class F>
  void each_own_plane(F&& fn) {
    S::pressure();
    const grid_shape& g = S::shape();
    std::vector<T> b(4 * g.sz);
    const T* q[4] = {b.data(), b.data() + g.sz, b.data() + 2 * g.sz, b.data() + 3 * g.sz};
    for (int k = S::parts().k0(); k < S::parts().k1(); ++k) {
      for (int c = 0; c < 4; ++c) S::read_local_plane(c, k, b.data() + c * g.sz);
      fn(k, q);
    }
  }

  // The fiber groups this process owns (every group in one process), their positions X^n
  // brought up to date from the markers.
  const std::vector<fiber_group<T>>& fibers() { return S::own_fibers(); }
  const std::vector<group_init>& group_shapes() const {
    return shapes_;
  }  // nf, np, wrap_shift, closed, entry, ids
  // Component c of group g of every fiber (c 0..2: X, 3..5: f*, 6..8: d) in the group's layout
  // (point k of fiber l at k ld + l, ld the group's lane-padded width): on rank 0 (one process:
  // the group's own array) until the next call; nullptr on the other ranks. A collective call
  // under MPI: each group's component moves alone, rank 0 holds one at a time.
  const T* component(int g, int c) {
    if (!w_) {
      const fiber_group<T>& fg = S::own_fibers()[g];
      const fiber_block<T>& b = c >= 6 ? fg.d : c >= 3 ? fg.f : fg.X;
      return (c % 3 == 0 ? b.x : c % 3 == 1 ? b.y : b.z).data();
    }
    gather_component(*w_, S::own_fibers(), S::shares(), shapes_, g, c, component_);
    return w_->rank() == 0 ? component_.data() : nullptr;
  }
  int group_ld(int g) const { return ranks_detail::padded(shapes_[g].nf); }
  // fn(l, a, b, shift, v) for every fiber l of group g on its owner, the values v (nv of each) to
  // rank 0 in fiber order into vals (fiber_outputs.hpp: fiber_values). Collective under MPI.
  template <class F>
  void fiber_values(int g, int nv, F&& fn, std::vector<double>& vals) {
    ff::fiber_values(w_, S::own_fibers(), S::shares(), shapes_, g, nv, fn, vals);
  }
  // Whether rank r owns any fibers.
  bool owns_fibers(int r) const { return !w_ || !S::shares().of[r].empty(); }

  // The markers' state alone (one process; the ranks write theirs by components) and its
  // restore (a checkpoint's: every point; under MPI every rank restores its own points).
  void save_markers(marker_state<T>& m) { S::save_own_markers(m); }
  void restore_markers(const marker_state<T>& m) {
    if (!w_)
      S::restore_own_markers(m);
    else {
      S::restore_own_markers(own_part(S::shares(), w_->rank(), S::corrections(), shapes_, m));
      this->fibers_of_step().markers().fiber_major();
    }
    S::place_sources();  // (the followers at the restored points)
  }

 private:
  slabs* w_;
  bool serving_ = false;            // rank 0 inside with_planes
  std::vector<group_init> shapes_;  // the groups' shapes: no points, no laws
  std::vector<T> component_;        // rank 0 under MPI: the last component gathered
};

// The solver's class templates, compiled once per precision (ib_solver_float.cpp and
// ib_solver_double.cpp): code that includes this header uses those instances of their
// members, not its own (a third of the build's time under the sanitizers); only the member
// templates (with_planes, each_plane, each_own_plane, by_planes, fiber_values) are still made
// where they are called. X: "extern template class", or "template class" where they are made.
#define FF_SOLVER_CLASSES(X, T) \
  X ib_solver<T>;               \
  X ib_step<T>;                 \
  X phases_step<T>;             \
  X phases_lattice<T>;          \
  X streamed_step<T>;           \
  X streamed_interp<T>;         \
  X streamed_lattice<T>;        \
  X implicit_coupling<T>;       \
  X ib_fibers<T>;               \
  X fiber_markers<T>;           \
  X partition<T>;               \
  X lattice_sources<T>;         \
  X marker_exchange<T>;         \
  X slab_partition<T>;          \
  X slab_zlines<T>;             \
  X zline_sweep<T>;             \
  X marker_routes<T>;
FF_SOLVER_CLASSES(extern template class, float)
FF_SOLVER_CLASSES(extern template class, double)

}  // namespace ff
