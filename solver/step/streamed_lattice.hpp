// The streamed step's lattice: its arrays in a plane_store (u^n, the READ copy; u, the WRITE copy
// that holds g, u*** and then u^{n+1}; the z-lines' factor rows cp and z; the spectrum; the
// pressure; the Poisson tables), the window buffers that never leave memory, and the kernels of
// one plane (or one block's rows, columns) that the passes call. ring(): which planes of each
// array the next block needs, for a store in files; in memory every plane is there.
#pragma once
#include <omp.h>

#include <array>
#include <vector>

#include "kernels/adi.hpp"
#include "kernels/fourier_toeplitz.hpp"
#include "kernels/stencil.hpp"
#include "kernels/zsolve_planes.hpp"
#include "kernels/zsweep.hpp"
#include "solver/step/fibers.hpp"
#include "solver/store/plane_store.hpp"

namespace ff {

template <class T>
class streamed_lattice {
 public:
  streamed_lattice(const step_config& cfg, int threads, const store_options& so)
      : cfg_(cfg),
        h_(T(1) / cfg.n),
        dt_(T(cfg.dt)),
        g_(make_shape<T>(cfg.n)),
        gr_(ring_shape(g_, so.files ? so.ring : cfg.n)),
        nt_(threads),
        st_(so),
        zs_(cfg.n, h_),
        ft_(g_, h_, cfg.simd, 1, 1),
        cf_{T(cfg.mu * cfg.dt / (cfg.rho * double(h_) * h_)), dt_ / (T(2) * h_)},
        inplace_(so.files || small(cfg.n)) {
    const int n = g_.n;
    const std::size_t pb = g_.sz * sizeof(T), sb = ft_.spec().cplane * sizeof(std::complex<T>);
    for (int c = 0; c < 3; ++c) ur_[c] = st_.add("u" + std::to_string(c) + "_read", pb, pb, n);
    for (int c = 0; c < 3; ++c) uw_[c] = st_.add("u" + std::to_string(c) + "_write", pb, pb, n);
    cp_ = st_.add("z_cp", pb, pb, n), cz_ = st_.add("z_z", pb, pb, n);
    sp_ = st_.add("spectrum", sb, sb, n), pr_ = st_.add("pressure", pb, pb, n);
    const std::size_t tb = std::size_t(n) * zs_.ld * sizeof(T);
    tmi_ = st_.add("poisson_mi", tb, tb, zs_.M), tz_ = st_.add("poisson_z", tb, tb, zs_.M);
    zsolve_tables(
        zs_, [&](int e, const T* mi, const T* z) { st_.write(tmi_, e, mi), st_.write(tz_, e, z); },
        [&](int e, int which) {
          const int a = which == 0 ? tmi_ : tz_;
          st_.need(a, e);
          return static_cast<const T*>(st_.slot(a, e));
        });
    st_.flush();
    for (auto* w : {&acc_, &y_, &x0_}) w->assign(std::size_t(g_.sz) * (w == &acc_ ? 5 : 3), T(0));
    // Blocks of B planes. In memory: a lattice up to 64^3 (its arrays fit the last-level cache)
    // is swept in place in blocks of 16; a larger one through window rings in blocks of 2 (the
    // window near the cores), its planes leaving for the store past the cache (bench/RESULTS.md:
    // the streamed schedule). In files: as many as the ring holds (b >= 2 B + 4), the store's
    // ring the window.
    block_ = so.files ? std::max(2, std::min(8, (so.ring - 4) / 2 / 2 * 2)) : small(n) ? 16 : 2;
    for (bw_ = 8; bw_ < 2 * block_ + 4;) bw_ *= 2;
    resident_ = so.files ? so.ring - block_ - 3 : n;
    if (!inplace_) {
      wk_.assign(std::size_t(g_.sz) * 3 * bw_, T(0)),
          wc_.assign(std::size_t(g_.sz) * 2 * bw_, T(0));
      sw_.assign(std::size_t(ft_.spec().cplane) * bw_, std::complex<T>(0));
    }
    pw_.assign(std::size_t(g_.sz) * bw_, T(0)), pseam_[0].assign(g_.sz, T(0)),
        pseam_[1] = pseam_[0];
    for (int t = 0; t < nt_; ++t) line_.emplace_back(adi_scratch_size<T>(n));
    for (int p = 0; p < 2; ++p) {
      zst_.emplace_back(zs_);
      zy_[p].assign(2 * std::size_t(zs_.n) * zs_.nxc, T(0)), zx0_[p] = zy_[p];
      down_[p].assign(zs_.M, {});
      rhs_[p].assign(g_.sz, T(0));
    }
    ke_.assign(n, 0), umax_.assign(n, 0), div_.assign(n, 0);
  }

  plane_store& store() { return st_; }
  static bool small(int n) { return n <= 64; }
  // What the store's arrays (in files: their rings) and the window buffers hold.
  std::size_t central_bytes() const {
    auto b = [](const auto& v) { return v.size() * sizeof(v[0]); };
    std::size_t s = st_.memory_bytes() + b(acc_) + b(y_) + b(x0_) + b(wk_) + b(wc_) + b(pw_) +
                    b(sw_) + b(pseam_[0]) + b(pseam_[1]);
    for (const auto& l : line_) s += b(l);
    for (const auto& z : zst_) s += b(z.mi) + b(z.P) + b(z.sy);
    for (int p = 0; p < 2; ++p) s += b(zy_[p]) + b(zx0_[p]) + b(rhs_[p]);
    return s + b(zs_.b) + b(zs_.zi);
  }
  const grid_shape& shape() const { return g_; }

 protected:
  T* plane(int a, int K) { return static_cast<T*>(st_.slot(a, K)); }
  T* reals(int K) { return reinterpret_cast<T*>(plane(sp_, K)); }
  vec_view<T> view(const std::array<int, 3>& a) {
    return {gr_, {plane(a[0], 0), plane(a[1], 0), plane(a[2], 0)}};
  }
  vec_view<const T> cview(const std::array<int, 3>& a) {
    return {gr_, {plane(a[0], 0), plane(a[1], 0), plane(a[2], 0)}};
  }
  T* acc(int r) { return acc_.data() + r * g_.sz; }
  // fn() by one thread between barriers, where a store in files must move planes.
  template <class F>
  void io(F&& fn) {
    if (!st_.files()) return;
#pragma omp barrier
#pragma omp master
    fn();
#pragma omp barrier
  }
  template <class F>
  void io_now(F&& fn) {  // by the calling thread
    if (st_.files()) fn();
  }
  void need(int a, int K) { st_.need(a, wrap(K, g_.n)); }
  void out(int a, int K) { st_.claim(a, K), st_.dirty(a, K); }  // written whole
  void need_u(const std::array<int, 3>& a, int K) {
    for (int c = 0; c < 3; ++c) need(a[c], K);
  }

  // The planes of the blocks (master thread; files only).
  void window_up(int K, int E) {  // block [K, E): u^n of K .. E+2, the window is the store
    const int n = g_.n;
    for (int P = K; P < E + 3 && P < n; ++P) {
      need_u(ur_, P);
      for (int c = 0; c < 3; ++c) out(uw_[c], P);
      out(cp_, P), out(cz_, P);
    }
    for (int P = E + 3; P < 2 * E - K + 3 && P < n; ++P)
      for (int c = 0; c < 3; ++c) st_.prefetch(ur_[c], P);
  }
  void window_x0() {
    const int n = g_.n;
    need(ur_[2], 0), need_u(uw_, 0), need_u(uw_, n - 1), need(cp_, n - 1), need(cz_, n - 1);
    for (int c = 0; c < 3; ++c) st_.dirty(uw_[c], 0);
  }
  // Back substitution of K .. m0; transforms hi .. lo.
  void window_down(int K, int m0, int lo, int hi) {
    for (int m = m0; m <= K; ++m) {
      need_u(uw_, m), need(cp_, m), need(cz_, m);
      for (int c = 0; c < 3; ++c) st_.dirty(uw_[c], m);
    }
    if (K + 1 < g_.n) need(cz_, K + 1);
    for (int P = hi; P >= lo; --P) {
      for (int d = -1; d <= 1; ++d) need_u(uw_, P + d);
      out(sp_, P);
      if (P + 2 < g_.n) need(sp_, P + 2);
    }
    for (int m = std::max(m0 - block_, 1); m < m0; ++m) {  // the next block's, read ahead
      for (int c = 0; c < 3; ++c) st_.prefetch(uw_[c], m);
      st_.prefetch(cp_, m), st_.prefetch(cz_, m);
    }
  }
  void window_down_end() {
    for (int P = 0; P < 4; ++P) need(sp_, P);
  }
  void window_up3(int K, int E, const std::vector<int>& grads) {
    for (int P = K; P < E; ++P) {
      need(sp_, P);
      if (want_p_) out(pr_, P);
      if (P >= 2) need(tmi_, zs_.M - P / 2), need(tz_, zs_.M - P / 2);
    }
    for (int P : grads) {
      need_u(uw_, P);
      for (int c = 0; c < 3; ++c) st_.dirty(uw_[c], P);
    }
    for (int P = E; P < E + block_ && P < g_.n; ++P) {  // the next block's, read ahead
      st_.prefetch(sp_, P);
      if (P >= 2) st_.prefetch(tmi_, zs_.M - P / 2), st_.prefetch(tz_, zs_.M - P / 2);
    }
  }
  void window_interp(int k0, int k1, bool read = false) {  // the boxes of indices k0 .. k1
    for (int P = k0 - 1; P <= k1 + 2; ++P) need_u(read ? ur_ : uw_, P);
  }

  // The window planes: u's components and the factor rows (cp, z) of plane K on the way up.
  // A lattice that fits the last-level cache is swept in place in the store (in memory), with
  // no window copies.
  T* wplane(int c, int K) {
    return inplace_ ? plane(uw_[c], K) : wk_.data() + (c * bw_ + (K & (bw_ - 1))) * g_.sz;
  }
  T* wfactor(int r, int K) {
    return inplace_ ? plane(r ? cz_ : cp_, K) : wc_.data() + (r * bw_ + (K & (bw_ - 1))) * g_.sz;
  }
  vec_view<T> wview() {  // the window as a lattice view (spreading)
    if (inplace_) return view(uw_);
    return {ring_shape(g_, bw_), {wplane(0, 0), wplane(1, 0), wplane(2, 0)}};
  }
  // u = u^n on plane P, rows [j0, j1): the plane's copy that the forces are spread into.
  void enter(int P, int j0, int j1) {
    for (int c = 0; c < 3; ++c) {
      const T* src = plane(ur_[c], P) + g_.sy * j0;
      std::copy(src, src + g_.sy * (j1 - j0), wplane(c, P) + g_.sy * j0);
    }
  }
  // Plane m leaves the window, rows [j0, j1): its eliminated u and factor rows to the store,
  // without reading the store first.
  void leave(int m, int j0, int j1) {
    if (inplace_) return;
    const index_t o = g_.sy * j0, len = g_.sy * (j1 - j0);
    for (int c = 0; c < 3; ++c) copy_out(plane(uw_[c], m) + o, wplane(c, m) + o, len);
    copy_out(plane(cp_, m) + o, wfactor(0, m) + o, len);
    copy_out(plane(cz_, m) + o, wfactor(1, m) + o, len);
  }
  // A window plane to the store: past the last-level cache with non-temporal stores (the store
  // is not read first), else plainly (the store stays in cache for the next pass).
  void copy_out(T* dst, const T* src, index_t len) { simd::stream_copy(dst, src, len); }
  // (50) along x, plane m: from u^n itself (forced = false: nothing was spread into the plane)
  // or from its window copy with the forces added; into the window.
  void sweep_x(int m, bool forced) {
    T* s = line_[omp_get_thread_num()].data();
    T* out[3] = {wplane(0, m), wplane(1, m), wplane(2, m)};
    const T* in[3] = {out[0], out[1], out[2]};
    if (!forced) in[0] = plane(ur_[0], m), in[1] = plane(ur_[1], m), in[2] = plane(ur_[2], m);
    if (cfg_.simd) return simd::adi_plane_x(cf_, g_.n, g_.sy, plane(ur_[0], m), in, out, s);
    const vec_view<T> one{ring_shape(g_, 1), {out[0], out[1], out[2]}};
    if (!forced)
      for (int c = 0; c < 3; ++c) std::copy(in[c], in[c] + g_.sz, out[c]);
    for (int j = 0; j < g_.n; ++j) ref::adi_line(0, cf_, plane(ur_[0], m), one, 0, j, s);
  }
  // (50) along y, plane m of the window.
  void sweep_y(int m) {
    T* s = line_[omp_get_thread_num()].data();
    T* d[3] = {wplane(0, m), wplane(1, m), wplane(2, m)};
    if (!cfg_.simd) {
      const vec_view<T> one{ring_shape(g_, 1), {d[0], d[1], d[2]}};
      for (int i = 0; i < g_.n; ++i) ref::adi_line(1, cf_, plane(ur_[1], m), one, 0, i, s);
      return;
    }
    constexpr int W = simd::width<T>;
    simd::adi_lanes(g_.n, (g_.n + W - 1) / W * W, cf_, plane(ur_[1], m), d, g_.sy, s);
  }
  zplanes<T> wz(int m) {
    return {{wplane(0, m), wplane(1, m), wplane(2, m)}, wfactor(0, m), wfactor(1, m)};
  }
  zplanes<T> zp(int m) {  // the store's planes (the way down)
    return {{plane(uw_[0], m), plane(uw_[1], m), plane(uw_[2], m)}, plane(cp_, m), plane(cz_, m)};
  }
  zsums<T> sums() { return {{acc(0), acc(1), acc(2), acc(3), acc(4)}}; }
  std::array<T*, 3> ybuf() { return {y_.data(), y_.data() + g_.sz, y_.data() + 2 * g_.sz}; }
  std::array<T*, 3> x0buf() { return {x0_.data(), x0_.data() + g_.sz, x0_.data() + 2 * g_.sz}; }
  // The nodes of rows [j0, j1) of a plane as z-lines lanes (the padding columns too, with
  // vectors).
  zlanes rows(int j0, int j1) const {
    constexpr int W = simd::width<T>;
    return {j0, j1, 0, cfg_.simd ? (g_.n + W - 1) / W * W : g_.n};
  }
  // Rows a z-lines call takes at once: the block's planes go through them while their rows (of
  // the 20-odd planes the z-lines touch) stay in L1.
  int row_chunk() const { return std::max(1, int(2048 / (g_.sy * sizeof(T)))); }
  // The z-lines of (50): the elimination of planes m0 .. m1 in the window, rows [j0, j1) (a
  // thread's: they stay in its cache from pass to pass), in chunks of rows.
  void zlines_forward(int m0, int m1, int j0, int j1) {
    for (int j = j0; j < j1; j += row_chunk())
      for (int m = std::max(m0, 1); m <= m1; ++m)
        (cfg_.simd ? simd::zsweep_forward<T>
                   : ref::zsweep_forward<T>)(cf_, m, g_.n, g_, plane(ur_[2], m), wz(m), wz(m - 1),
                                             sums(), rows(j, std::min(j + row_chunk(), j1)));
  }
  // x_0 into plane 0 of the store and into the window's copy of it; then the last plane leaves.
  void zlines_x0(const zlanes& r) {
    const int n = g_.n;
    T* d0[3] = {plane(uw_[0], 0), plane(uw_[1], 0), plane(uw_[2], 0)};
    (cfg_.simd ? simd::zsweep_x0<T> : ref::zsweep_x0<T>)(cf_, n, g_, plane(ur_[2], 0), d0,
                                                         wz(n - 1), sums(), r);
    const auto x0 = x0buf();
    for (int c = 0; c < 3; ++c)
      std::copy(d0[c] + g_.sy * r.j0, d0[c] + g_.sy * r.j1, x0[c] + g_.sy * r.j0);
    leave(n - 1, r.j0, r.j1);
  }
  // The back substitution of planes m1 down to m0, rows [j0, j1) in chunks.
  void zlines_back(int m1, int m0, int j0, int j1) {
    const int n = g_.n;
    const auto y = ybuf(), x0 = x0buf();
    for (int j = j0; j < j1; j += row_chunk())
      for (int m = m1; m >= m0; --m) {
        const T* next = m + 1 < n ? plane(cz_, m + 1) : nullptr;
        (cfg_.simd ? simd::zsweep_back<T>
                   : ref::zsweep_back<T>)(m, n, g_, zp(m), next, y.data(), x0.data(),
                                          rows(j, std::min(j + row_chunk(), j1)));
      }
  }
  int worker(int P) const { return nt_ == 1 ? 0 : P % 2; }
  std::complex<T>* wspec(int P) {
    return inplace_ ? reinterpret_cast<std::complex<T>*>(reals(P))
                    : sw_.data() + (P & (bw_ - 1)) * ft_.spec().cplane;
  }
  T* wpressure(int P) { return pw_.data() + (P & (bw_ - 1)) * g_.sz; }
  // Plane P's divergence (53) and 2D FFT (any thread), into the window.
  void transform(int P) {
    T* rhs = line_[omp_get_thread_num()].data();  // the divergence, addressed as u's plane P
    (cfg_.simd ? simd::divergence<T> : ref::divergence<T>)(cview(uw_), h_, T(cfg_.rho / cfg_.dt),
                                                           rhs - gr_.slot(P), P, P + 1);
    ft_.forward_plane(rhs, wspec(P));
  }
  // The elimination of plane P's sub-lattice z-systems (worker P % 2, the planes of its
  // sub-lattice from the top down), then the plane to the store.
  void eliminate(int P) {
    if (omp_get_thread_num() != worker(P)) return;
    const int m = P / 2, e = m == 0 ? 0 : zs_.M - m;
    T* r = reinterpret_cast<T*>(wspec(P));
    (cfg_.simd ? simd::zsolve_down<T>
               : ref::zsolve_down<T>)(zs_, e, r,
                                      e >= 2 ? reinterpret_cast<T*>(wspec(P + 2)) : nullptr,
                                      zst_[P % 2]);
    const auto lanes = null_lanes(zs_);
    for (int i = 0; i < 8; ++i) down_[P % 2][m][i] = r[lanes[i]];
    if (!inplace_) copy_out(reals(P), r, 2 * ft_.spec().cplane);
  }
  void poisson_x0() {
    for (int p = 0; p < 2; ++p) {
      if (omp_get_thread_num() != worker(p)) continue;
      (cfg_.simd ? simd::zsolve_x0<T> : ref::zsolve_x0<T>)(zs_, reals(p), reals(p + 2), zst_[p],
                                                           zx0_[p].data());
      zsolve_null(zs_, down_[p], zst_[p]);
    }
  }

  step_config cfg_;
  T h_, dt_;
  grid_shape g_, gr_;  // the lattice, and its arrays as the store holds them
  int nt_;
  plane_store st_;
  zsystem<T> zs_;
  fourier_toeplitz<T> ft_;  // the plane plans (its own spectrum: one plane)
  adi_coeffs<T> cf_;
  std::array<int, 3> ur_, uw_;
  int cp_, cz_, sp_, pr_, tmi_, tz_;
  aligned_vector<T> acc_, y_, x0_;             // the z-lines' sums, y, x_0: planes in memory
  std::vector<aligned_vector<T>> line_;        // ADI scratch, one per thread
  std::vector<zsolve_state<T>> zst_;           // each sub-lattice's elimination
  aligned_vector<T> zy_[2], zx0_[2], rhs_[2];  // per sub-lattice: y, x_0; a divergence plane
  std::vector<std::array<T, 8>> down_[2];      // the null modes' values, per plane m
  std::vector<double> ke_, umax_, div_;        // per plane: sum |u|^2, max |u|^2, max |D.u|
  // The planes a pass works on while they are in its window, in memory always (cache): u and
  // the z factor rows on the way up, the spectrum on the way down, the pressure on the way up.
  int block_, bw_, resident_;  // B planes a block; the window's ring; the planes of u resident
  aligned_vector<T> wk_, wc_, pw_, pseam_[2];  // pseam_: p of planes 0, 1 for the last gradients
  aligned_vector<std::complex<T>> sw_;
  bool diag_valid_ = false, div_valid_ = false, want_div_ = false;
  bool want_energy_ = true, want_p_ = true;
  bool inplace_;  // the window is the store itself (a store in files: its ring)
};

}  // namespace ff
