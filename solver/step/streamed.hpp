// The step as three passes over the z-planes, the paper's small central memory: every N^3 array
// is a record of planes in a plane_store (memory, or files with a ring of b planes each), and
// each plane gets all the work local to it and its neighbours while it is in the window:
//   pass 1, up:   spreading into plane K (48)-(49), its x- and y-sweeps (50), the z-elimination;
//   pass 2, down: the z back substitution, the divergence, the 2D FFT, the Poisson elimination
//                 (53) of the plane's sub-lattice (top down);
//   pass 3, up:   the Poisson back substitution, the inverse FFT, the gradient (51), u^{n+1},
//                 the interpolation (54) at X^n, X^{n+1}, and (45) at X^{n+1} for the next step.
// Newton (44)-(47) stays between steps, on the fiber groups. Blocks of B planes; the threads
// split a block's rows (spreading, z-lines) or planes (x- and y-sweeps, gradients; one FFT
// worker per sub-lattice). Element by element the arithmetic of phases_step: the same state, bit
// for bit.
#pragma once
#include <array>
#include <complex>
#include <vector>

#include "kernels/zsolve_planes.hpp"
#include "kernels/zsweep.hpp"
#include "solver/step/body_force.hpp"
#include "solver/step/streamed_interp.hpp"

namespace ff {

template <class T>
class streamed_step : public streamed_interp<T> {
  using L = streamed_interp<T>;
  using L::cfg_, L::h_, L::dt_, L::g_, L::gr_, L::nt_, L::st_, L::ur_, L::uw_;

 public:
  streamed_step(const step_config& cfg, int threads, const store_options& so)
      : L(cfg, threads, so), body_(cfg.body_force, cfg.n) {
    this->defer_.resize(threads);
  }

  // One step (44)-(54). Returns the Newton iterations, -1 if Newton failed (the state unchanged).
  int step(ib_fibers<T>& fib, timer& t) {
    fib.markers().sort(h_, u_valid_);  // X^n and U^n, by plane
    if (!u_valid_) interpolate_from_store(fib), u_valid_ = true, ++ops.interpolations;
    t.lap(ph_update);
    fib.predict();
    const int its = fib.implicit_forces();  // (44)-(47)
    t.lap(ph_newton);
    if (its < 0) return its;
    st_.defer_errors(true);  // nothing may leave the parallel region: I/O errors wait for flush()
#pragma omp parallel num_threads(nt_)
    {
      pass_up_sweeps(fib);
#pragma omp single
      t.lap(ph_pass1);
      pass_down_fft();
#pragma omp single
      t.lap(ph_pass2);
      pass_up_interp(fib);
    }
    st_.defer_errors(false);
    st_.flush();
    std::swap(ur_, uw_);  // the WRITE copy holds u^{n+1}: the next step's READ copy
    ++done_;
    ++ops.spreadings, ++ops.poisson_solves, ops.interpolations += 2;  // (54), and (45) ahead
    this->diag_valid_ = this->want_energy_, this->div_valid_ = this->want_div_;
    t.lap(ph_pass3);
    return its;
  }
  void velocity_changed() { u_valid_ = false, this->diag_valid_ = false; }
  op_counts ops;  // the operations applied since construction
  // Steps completed; the last one undone: u^n is still the WRITE copy (nothing has written it
  // since), so the copies change roles back.
  long steps_done() const { return done_; }
  void undo_step() {
    std::swap(ur_, uw_), --done_;
    velocity_changed();
  }

 private:
  // fn(t, team) for the block's rows (t's share of rows [0, n)).
  std::pair<int, int> my_rows() const {  // a thread's rows: the same in every pass
    return share(g_.n, omp_get_thread_num(), omp_get_num_threads());
  }
  // Pass 1 over the blocks [K, E) of B planes, going up. A plane that forces are spread into
  // enters the window as a copy u = u^n three planes ahead; each occurrence of a plane index is
  // spread into the planes it reaches (scatter.hpp: the order of any decomposition), rows split
  // among the threads. Then each plane's x- and y-sweeps on one thread (taken dynamically), the
  // z-elimination of the block, rows split, and the planes below it leave the window.
  void pass_up_sweeps(ib_fibers<T>& fib) {
    const int n = g_.n, B = this->block_;
    const auto rows = my_rows();
    const int j0 = rows.first, j1 = rows.second;
    const T scale = T(cfg_.dt / cfg_.rho);
    const auto& ms = fib.markers().sorted;
    auto count = [&](int K) { return ms.plane_end(wrap(K, n)) - ms.plane_begin(wrap(K, n)); };
    auto forced = [&](int P) {  // plane P gets terms from the markers of indices P-2 .. P+1
      return body_.on() || count(P - 2) + count(P - 1) + count(P) + count(P + 1) > 0;
    };
    auto enter = [&](int P) {
      if (P < n && forced(P)) this->enter(P, j0, j1);
    };
    auto spread = [&](int K) {
      fib.spread_index(this->wview(), scale, K, std::max(K - 1, 0), std::min(K + 3, n), j0, j1);
    };
    L::io([&] { L::window_up(0, std::min(B, n)); });
    for (int P = 0; P < 3; ++P) enter(P);
    for (int K = -2; K <= 0; ++K) spread(K);
    for (int K = 0; K < n; K += B) {
      const int E = std::min(K + B, n);
      L::io([&] { L::window_up(K, E); });
      for (int P = K + 3; P < E + 3; ++P) enter(P);
      for (int o = K + 1; o <= E; ++o) spread(o);
#pragma omp barrier
#pragma omp for schedule(dynamic, 1) nowait
      for (int m = K; m < E; ++m) {
        if (body_.on()) body_.add(this->wview(), m, scale);  // (49), after the fibers' terms
        this->sweep_x(m, forced(m)), this->sweep_y(m);
      }
#pragma omp barrier
      this->zlines_forward(K, E - 1, j0, j1);
      for (int m = std::max(K - 1, 0); m < E - 1; ++m) this->leave(m, j0, j1);
    }
#pragma omp barrier
    L::io([&] { L::window_x0(); });
    this->zlines_x0(this->rows(j0, j1));
#pragma omp barrier
  }
  // Pass 2 over the blocks of B planes, going down: the z back substitution, then the
  // divergence, 2D FFT and Poisson elimination of every plane whose neighbours are final (worker
  // P % 2 of the two sub-lattices, each in its planes' order).
  void pass_down_fft() {
    const int n = g_.n, B = this->block_;
    const auto rows = my_rows();
    const int j0 = rows.first, j1 = rows.second;
    int next = n - 1;  // the highest plane not yet transformed
    for (int K = n - 1; K >= 1; K -= B) {
      const int lo = std::max(K - B + 1, 1);
      const int lowest = lo > 1 ? lo + 1 : 0;  // final: 0 and lo .. n-1; the last block all
      L::io([&] { L::window_down(K, lo, lowest, next); });
      this->zlines_back(K, lo, j0, j1);
#pragma omp barrier
#pragma omp for schedule(dynamic, 1)
      for (int P = lowest; P <= next; ++P) this->transform(P);
      for (int P = next; P >= lowest; --P) this->eliminate(P);
      next = lowest - 1;
    }
#pragma omp barrier
    L::io([&] { L::window_down_end(); });
    this->poisson_x0();
#pragma omp barrier
  }
  // Pass 3 over the blocks [K, E), going up: the Poisson back substitution and inverse FFT
  // (worker P % 2), the gradient of the planes whose pressure neighbours are known, and the
  // markers whose boxes are final: (54), X^{n+1}, then (45) a block later.
  void pass_up_interp(ib_fibers<T>& fib) {
    const int n = g_.n, B = this->block_, me = omp_get_thread_num(), team = omp_get_num_threads();
    int graded = 0;                  // the gradient of planes 1 .. graded is done
    int k54 = 1, k45 = 1, kdiv = 2;  // markers of indices 2 .. k done; |D.u| of planes 2 .. kdiv-1
    std::vector<int> grads;
    for (int K = 0; K < n; K += B) {
      const int E = std::min(K + B, n), top = E - 2;  // p known: 0 .. E-1; u final: 1 .. top
      grads.clear();
      for (int P = graded + 1; P <= top; ++P) grads.push_back(P);
      if (E == n) grads.push_back(n - 1), grads.push_back(0);
      graded = std::max(graded, top);
      L::io([&] { L::window_up3(K, E, grads); });
      for (int P = K; P < E; ++P) this->solve_up(P);
#pragma omp barrier
#pragma omp for schedule(dynamic, 1)
      for (int P = K; P < E; ++P) this->inverse(P);
      if (E == n && me == 0) this->restore_seam();
#pragma omp barrier
#pragma omp for schedule(dynamic, 1)
      for (size_t i = 0; i < grads.size(); ++i) this->gradient(grads[i]);
      if (top < 2) continue;
      for (int P = kdiv; P <= top - 1 && this->want_div_; ++P)
        if (P % team == me) this->measure_div(uw_, P, this->line_[me].data());
      kdiv = std::max(kdiv, top);
      if (top - 2 > k54) {
        const auto [m0, m1] = this->markers_of(fib, k54 + 1, top - 2);
        this->interp_54(fib, m0, m1), k54 = top - 2;
      }
#pragma omp barrier
      if (top - 3 > k45) {
        const auto [m0, m1] = this->markers_of(fib, k45 + 1, top - 3);
        const int lo = st_.files() ? std::max(1, top - this->resident_) : 1;
        this->interp_45(fib, m0, m1, lo, top), k45 = top - 3;
      }
    }
#pragma omp barrier
    for (int P = 0; P < n && this->want_div_; ++P)  // the planes left, neighbours all final
      if ((P < 2 || P >= kdiv) && (st_.files() ? me == 0 : P % team == me)) {
        this->io_now(
            [&] { this->need_u(uw_, P - 1), this->need_u(uw_, P), this->need_u(uw_, P + 1); });
        this->measure_div(uw_, P, this->line_[me].data());
      }
#pragma omp barrier
    this->interp_rest(fib, k54, k45);
#pragma omp barrier
  }
  // (45) at X^n from u^n in the store: the first step, or after the state was set.
  void interpolate_from_store(ib_fibers<T>& fib) {
    if (!st_.files()) return fib.interpolate_all(this->cview(ur_));
    const auto& ms = fib.markers().sorted;
    for (int k = 0; k < g_.n; ++k) {
      if (ms.plane_end(k) <= ms.plane_begin(k)) continue;
      this->window_interp(k, k, true);
      fib.interpolate(this->cview(ur_), ms.plane_begin(k), ms.plane_end(k) - ms.plane_begin(k));
    }
  }

  bool u_valid_ = false;  // the markers' U is U^n at X^n (interpolated by the last pass 3)
  long done_ = 0;
  body_force body_;  // the fluid's body force (or none)
};

}  // namespace ff
