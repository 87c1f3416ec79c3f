// The Poisson solver of the projection (53) as an object: the FFTW plans (made once), the
// spectrum and the z-systems' factors (kernels/poisson.hpp). solve() leaves p with zero mean on
// each of the 8 parity sub-lattices (the null space of D.G).
#pragma once
#include <mutex>
#include <vector>

#include "kernels/fftw.hpp"
#include "kernels/poisson.hpp"

namespace ff {

template <class T>
class fourier_toeplitz {
 public:
  using api = fftw_api<T>;
  // simd: the z-solves by simd::zsolve (lanes over Fourier modes), else ref::zsolve. threads:
  // the callers of zsolve at once (scratch each). planes: the spectrum's planes (n; fewer for a
  // streamed pass that keeps only a window of them). [k0, k1): an MPI rank's planes of the
  // spectrum and its rows of every plane for the z-solves, in a second buffer (the caller
  // transposes between them); k1 < 0 or [0, n): every plane. Reproducible plans: see plane_plan.
  fourier_toeplitz(const grid_shape& g, T h, bool simd = false, int threads = 1, int planes = -1,
                   int k0 = 0, int k1 = -1)
      : g_(g),
        h_(h),
        simd_(simd),
        k0_(split(g, k0, k1) ? k0 : 0),
        sp_(g.n, split(g, k0, k1) ? k1 - k0 : planes),
        rows_(split(g, k0, k1) ? spectrum<T>(g.n, g.n, k0, k1 - k0) : spectrum<T>()),
        zs_(g.n, h) {
    for (int t = 0; t < threads; ++t) scratch_.emplace_back(simd::zsolve_scratch_size<T>(g.n));
    aligned_vector<T> plane(g.sz);
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    fwd_ = plane_plan(g.n, int(g.sy), plane.data(), sp_.plane(0), true);
    inv_ = plane_plan(g.n, int(g.sy), plane.data(), sp_.plane(0), false);
  }
  ~fourier_toeplitz() {
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    api::destroy(fwd_);
    api::destroy(inv_);
  }
  fourier_toeplitz(const fourier_toeplitz&) = delete;
  fourier_toeplitz& operator=(const fourier_toeplitz&) = delete;

  // 2D r2c of planes k0 <= k < k1 of rhs (rhs is not modified).
  void forward(const T* rhs, int k0, int k1) {
    for (int k = k0; k < k1; ++k) forward_plane(rhs + g_.slot(k), sp_.plane(k - k0_));
  }
  // Rows ky0 <= ky < ky1 of the spectrum, with caller t's scratch (t < threads).
  void zsolve(int ky0, int ky1, int t = 0) {
    spectrum<T>& s = rows_.n ? rows_ : sp_;
    if (simd_)
      simd::zsolve(s, zs_, scratch_[t].data(), ky0, ky1);
    else
      ref::zsolve(s, zs_, scratch_[t].data(), ky0, ky1);
  }
  // 2D c2r of planes k0 <= k < k1 into p (destroys those planes of the spectrum).
  void inverse(T* p, int k0, int k1) {
    for (int k = k0; k < k1; ++k) inverse_plane(sp_.plane(k - k0_), p + g_.slot(k));
  }
  void solve(const T* rhs, T* p) {
    forward(rhs, 0, g_.n);
    zsolve(0, g_.n);
    inverse(p, 0, g_.n);
  }
  // One plane with the same plans (any 64-byte aligned plane and spectrum plane).
  void forward_plane(const T* rhs, std::complex<T>* out) {
    api::r2c(fwd_, const_cast<T*>(rhs), out);
  }
  void inverse_plane(std::complex<T>* in, T* p) { api::c2r(inv_, in, p); }
  spectrum<T>& spec() { return sp_; }
  spectrum<T>& rows() { return rows_; }  // an MPI rank's rows of every plane (else empty)
  // The spectrum's planes and rows in storage of `capacity` reals each (64-byte aligned) that
  // the caller keeps free between forward() and inverse(), where it is large enough.
  void lend(T* planes, T* rows, std::size_t capacity) {
    sp_.lend(planes, capacity), rows_.lend(rows, capacity);
  }
  std::size_t bytes() const { return (sp_.c.size() + rows_.c.size()) * sizeof(std::complex<T>); }
  const zsystem<T>& zsys() const { return zs_; }
  bool simd() const { return simd_; }
  // Whether [k0, k1) is a part of the planes (else every plane).
  static bool split(const grid_shape& g, int k0, int k1) { return k1 >= 0 && k1 - k0 < g.n; }

 private:
  grid_shape g_;
  T h_;
  bool simd_;
  int k0_;  // the first plane of sp_
  spectrum<T> sp_, rows_;
  zsystem<T> zs_;
  std::vector<aligned_vector<T>> scratch_;
  typename api::plan fwd_, inv_;
};

}  // namespace ff
