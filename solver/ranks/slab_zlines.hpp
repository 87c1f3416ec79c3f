// The z-lines of the ADI sweep (50) across MPI slabs, by the pipelined recurrence: the planes'
// elimination front passes from rank to rank (up: plane k1 - 1's factors and eliminated values
// with the periodic sums), x_0 on rank 0 from the last plane's, then the back substitution
// passes down. Each rank's rows go in chunks, so that rank r + 1 eliminates chunk c while rank r
// goes on with chunk c + 1. The per-plane kernels of the streamed schedule (kernels/zsweep.hpp):
// element by element the arithmetic of the z-sweep of a whole lattice, so the same bits. What
// moves is a few planes per rank boundary, not the lattice (the transposes' alternative).
#pragma once
#include <omp.h>

#include <algorithm>
#include <array>
#include <vector>

#include "kernels/zsweep.hpp"
#include "solver/ranks/slabs.hpp"
#include "solver/step/partition.hpp"

namespace ff {

template <class T>
class slab_zlines : public zline_sweep<T> {
 public:
  slab_zlines(slabs& mp, const grid_shape& g, bool simd, int threads)
      : zline_sweep<T>(g, simd, threads), mp_(mp), buf_(size_t(g.sz) * nbuf) {}

  // u (three components) swept along z in place, convected by w = conv (u_z^n); cp, z: two
  // arrays of shape g for the factors of every plane, free during the sweep (the step lends
  // its divergence and pressure arrays: the projection fills them afterwards).
  void sweep(const adi_coeffs<T>& cf, const T* conv, T* const u[3], T* cp, T* z) override {
    cp_ = cp, z_ = z, cf_ = cf, conv_ = conv, u_ = u;
    const int r = mp_.rank(), P = mp_.size(), rows = chunk_rows();
    for (int j = 0; j < g_.n; j += rows) forward(j, std::min(j + rows, g_.n), r, P);
    mp_.wait_sends();  // the front sent up holds plane k1 - 1 of u, which back() overwrites
    if (r == 0)        // (x_0's sends hold plane 0, which back() leaves as it is: no wait for them)
      for (int j = 0; j < g_.n; j += rows) x0(j, std::min(j + rows, g_.n), P);
    for (int j = 0; j < g_.n; j += rows) back(j, std::min(j + rows, g_.n), r, P);
    mp_.wait_sends();
  }

 private:
  // Plane buffers: the front from below (cp, z, d0-2), the sums (P, z_1, y_1 of 3), the last
  // plane's front and sums (rank 0), y (3), z from above, x_0 (3).
  enum {
    front = 0,
    acc = 5,
    last = 10,
    last_acc = 15,
    ybuf = 20,
    znext = 23,
    x0buf = 24,
    nbuf = 27
  };
  T* b(int i) { return buf_.data() + size_t(i) * g_.sz; }
  T* at(T* a, int m) { return a + g_.slot(m); }
  T* ud(int c, int m) { return u_[c] + g_.slot(m); }
  zplanes<T> plane(int m) { return {{ud(0, m), ud(1, m), ud(2, m)}, at(cp_, m), at(z_, m)}; }
  zplanes<T> buffered(int i) { return {{b(i + 2), b(i + 3), b(i + 4)}, b(i), b(i + 1)}; }
  zsums<T> sums(int i) { return {{b(i), b(i + 1), b(i + 2), b(i + 3), b(i + 4)}}; }
  int chunk_rows() const { return std::max(1, (g_.n + 4 * mp_.size() - 1) / (4 * mp_.size())); }
  // fn(lanes) for rows [j0, j1), the rows shared by the threads.
  template <class F>
  void rows(int j0, int j1, F&& fn) {
    constexpr int W = simd::width<T>;
    const int i1 = simd_ ? (g_.n + W - 1) / W * W : g_.n;
#pragma omp parallel num_threads(nt_)
    {
      const auto [a, e] = share(j1 - j0, omp_get_thread_num(), omp_get_num_threads());
      if (a < e) fn(zlanes{j0 + a, j0 + e, 0, i1});
    }
  }
  std::array<T*, 10> front_of(int m, int sums_at) {  // plane m's cp, z, d and the sums
    return {at(cp_, m), at(z_, m),      ud(0, m),       ud(1, m),       ud(2, m),
            b(sums_at), b(sums_at + 1), b(sums_at + 2), b(sums_at + 3), b(sums_at + 4)};
  }
  void forward(int j0, int j1, int r, int P) {
    const int k0 = mp_.k0(), k1 = mp_.k1(), n = g_.n;
    if (r > 0) {
      T* in[10] = {b(front), b(front + 1), b(front + 2), b(front + 3), b(front + 4),
                   b(acc),   b(acc + 1),   b(acc + 2),   b(acc + 3),   b(acc + 4)};
      mp_.recv_rows(r - 1, in, 10, g_.sy, j0, j1, tag(0, j0));
    }
    rows(j0, j1, [&](const zlanes& l) {  // a few rows at a time through the planes
      for (zlanes r1 = l; r1.j0 < l.j1; r1.j0 += rc()) {
        r1.j1 = std::min(r1.j0 + rc(), l.j1);
        for (int m = std::max(k0, 1); m < k1; ++m) {
          const zplanes<T> prev = m - 1 >= k0 ? plane(m - 1) : buffered(front);
          (simd_ ? simd::zsweep_forward<T> : ref::zsweep_forward<T>)(cf_, m, n, g_,
                                                                     conv_ + g_.slot(m), plane(m),
                                                                     prev, sums(acc), r1);
        }
      }
    });
    const auto out = front_of(k1 - 1, acc);
    mp_.send_rows(r + 1 < P ? r + 1 : 0, out.data(), 10, g_.sy, j0, j1, tag(r + 1 < P ? 0 : 1, j0),
                  ex_pipeline_adi);
  }
  void x0(int j0, int j1, int P) {  // rank 0: x_0 from the last plane's front, then to all
    T* in[10] = {b(last),     b(last + 1),     b(last + 2),     b(last + 3),     b(last + 4),
                 b(last_acc), b(last_acc + 1), b(last_acc + 2), b(last_acc + 3), b(last_acc + 4)};
    mp_.recv_rows(P - 1, in, 10, g_.sy, j0, j1, tag(1, j0));
    T* d0[3] = {ud(0, 0), ud(1, 0), ud(2, 0)};
    rows(j0, j1, [&](const zlanes& l) {
      (simd_ ? simd::zsweep_x0<T> : ref::zsweep_x0<T>)(cf_, g_.n, g_, conv_ + g_.slot(0), d0,
                                                       buffered(last), sums(last_acc), l);
    });
    for (int q = 1; q < P; ++q) mp_.send_rows(q, d0, 3, g_.sy, j0, j1, tag(2, j0), ex_pipeline_adi);
  }
  void back(int j0, int j1, int r, int P) {
    const int k0 = mp_.k0(), k1 = mp_.k1(), n = g_.n;
    T* x0p[3] = {ud(0, 0), ud(1, 0), ud(2, 0)};
    if (r > 0) {
      for (int c = 0; c < 3; ++c) x0p[c] = b(x0buf + c);
      mp_.recv_rows(0, x0p, 3, g_.sy, j0, j1, tag(2, j0));
    }
    T* y[3] = {b(ybuf), b(ybuf + 1), b(ybuf + 2)};
    if (r + 1 < P) {
      T* in[4] = {y[0], y[1], y[2], b(znext)};
      mp_.recv_rows(r + 1, in, 4, g_.sy, j0, j1, tag(3, j0));
    }
    rows(j0, j1, [&](const zlanes& l) {
      for (zlanes r1 = l; r1.j0 < l.j1; r1.j0 += rc()) {
        r1.j1 = std::min(r1.j0 + rc(), l.j1);
        for (int m = k1 - 1; m >= std::max(k0, 1); --m) {
          const T* next = m + 1 < n ? (m + 1 < k1 ? at(z_, m + 1) : b(znext)) : nullptr;
          (simd_ ? simd::zsweep_back<T> : ref::zsweep_back<T>)(m, n, g_, plane(m), next, y, x0p,
                                                               r1);
        }
      }
    });
    if (r > 0) {
      T* out[4] = {y[0], y[1], y[2], at(z_, k0)};
      mp_.send_rows(r - 1, out, 4, g_.sy, j0, j1, tag(3, j0), ex_pipeline_adi);
    }
  }
  // Rows a kernel call takes: about 4 KiB of each plane, its sums and front stay in L1.
  int rc() const { return std::max(1, int(4096 / (g_.sy * sizeof(T)))); }
  // A stage's messages between two ranks go and are received in chunk order (MPI does not
  // overtake), so one tag per stage and plane buffer: below 32767, the least MPI_TAG_UB.
  static int tag(int stage, int /*j0*/) { return slabs::tag_pipeline + stage * 16; }

  using zline_sweep<T>::g_, zline_sweep<T>::simd_, zline_sweep<T>::nt_;
  slabs& mp_;
  T *cp_ = nullptr, *z_ = nullptr;  // the factors (cp, z) of every plane
  aligned_vector<T> buf_;           // plane buffers
  adi_coeffs<T> cf_{};
  const T* conv_ = nullptr;
  T* const* u_ = nullptr;
};

}  // namespace ff
