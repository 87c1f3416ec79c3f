// The projection's Poisson problem (53), D.G p = rhs, by the Fourier-Toeplitz method: 2D FFT of
// every z-plane, then for each Fourier mode (kx, ky) a z-problem coupling z and z +- 2h that
// splits into two periodic tridiagonal systems (even and odd planes), then the inverse FFT.
#pragma once
#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "kernels/fftw.hpp"
#include "kernels/simd.hpp"
#include "kernels/tridiag.hpp"
#include "layout/grid.hpp"

namespace ff {

// Fourier coefficients of all planes: plane k, row ky, column kx at k*cplane + ky*nxc + kx.
template <class T>
struct spectrum {
  int n = 0, nxc = 0;
  index_t cplane = 0;
  aligned_vector<std::complex<T>> c;
  explicit spectrum(int nn = 0) : n(nn), nxc(nn / 2 + 1) {
    // Planes start on cache lines; neither the plane stride nor the two-plane stride of the
    // sub-lattice z-solves may be a bad stride (a multiple of 4 KiB maps them onto one set).
    const index_t line = cache_line / sizeof(std::complex<T>);
    cplane = (index_t(n) * nxc + line - 1) / line * line;
    while (bad_stride(cplane, sizeof(std::complex<T>)) ||
           bad_stride(2 * cplane, sizeof(std::complex<T>)))
      cplane += line;
    c.assign(cplane * n, std::complex<T>(0));
  }
  std::complex<T>* plane(int k) { return c.data() + k * cplane; }
};

// sigma(kx, ky) = sin^2(2 pi kx / n) + sin^2(2 pi ky / n): minus h^2 times the x-y symbol of
// D.G. Exactly zero (a null mode, gauged) when kx, ky are both in {0, n/2}.
template <class T>
T xy_symbol(int kx, int ky, int n) {
  if ((kx == 0 || 2 * kx == n) && (ky == 0 || 2 * ky == n)) return T(0);
  const double sx = std::sin(2 * M_PI * kx / n), sy = std::sin(2 * M_PI * ky / n);
  return T(sx * sx + sy * sy);
}

namespace ref {

// The z-problem of mode (kx, ky) on sub-lattice `parity`: with M = n/2 planes k = 2m + parity,
// p_{m+1} + p_{m-1} - (2 + 4 sigma) p_m = 4 h^2 rhs_m (scaled by 1/n^2 for the inverse FFT).
// Null modes get zero mean. scratch holds 8 (n/2) values.
template <class T>
void zsolve_mode(spectrum<T>& sp, int kx, int ky, int parity, T h, T* scratch) {
  const int M = sp.n / 2;
  T *a = scratch, *b = a + M, *c = b + M, *work = c + M, *re = work + 3 * M, *im = re + M;
  const T sigma = xy_symbol<T>(kx, ky, sp.n);
  for (int m = 0; m < M; ++m) a[m] = T(1), b[m] = -(T(2) + T(4) * sigma), c[m] = T(1);
  periodic_tridiag_factor(M, a, b, c, work, sigma == T(0));
  const T scale = T(4) * h * h / (T(sp.n) * T(sp.n));
  for (int m = 0; m < M; ++m) {
    const std::complex<T> v = sp.plane(2 * m + parity)[index_t(ky) * sp.nxc + kx];
    re[m] = scale * v.real();
    im[m] = scale * v.imag();
  }
  periodic_tridiag_solve(M, a, c, work, re);
  periodic_tridiag_solve(M, a, c, work, im);
  if (sigma == T(0)) {  // gauge: zero mean on the sub-lattice
    T mr = 0, mi = 0;
    for (int m = 0; m < M; ++m) mr += re[m], mi += im[m];
    for (int m = 0; m < M; ++m) re[m] -= mr / T(M), im[m] -= mi / T(M);
  }
  for (int m = 0; m < M; ++m)
    sp.plane(2 * m + parity)[index_t(ky) * sp.nxc + kx] = std::complex<T>(re[m], im[m]);
}

// z-solves of the modes with ky0 <= ky < ky1 (rows of the spectrum), both sub-lattices.
template <class T>
void zsolve(spectrum<T>& sp, T h, T* scratch, int ky0 = 0, int ky1 = -1) {
  if (ky1 < 0) ky1 = sp.n;
  for (int ky = ky0; ky < ky1; ++ky)
    for (int kx = 0; kx < sp.nxc; ++kx)
      for (int parity = 0; parity < 2; ++parity) zsolve_mode(sp, kx, ky, parity, h, scratch);
}

}  // namespace ref

namespace simd {

// Reals of one spectrum row: 2 (n/2 + 1) lanes, re and im of mode kx sharing b(kx, ky).
template <class T>
index_t zsolve_scratch_size(int n) {
  const index_t lanes = (2 * (n / 2 + 1) + width<T> - 1) / width<T> * width<T>;
  return (3 * index_t(n / 2) + 1) * lanes + 4 * index_t(n);  // + the tail's ref::zsolve_mode
}

// Same contract as ref::zsolve. Lanes run over the reals of a row ky (all kx at once); the
// recurrence runs over the planes of a sub-lattice. Lanes past the last full vector (the
// Nyquist column for n = 64) go through ref::zsolve_mode. scratch: zsolve_scratch_size<T>(n),
// aligned to 64 bytes.
template <class T>
void zsolve(spectrum<T>& sp, T h, T* scratch, int ky0 = 0, int ky1 = -1) {
  constexpr int W = width<T>;
  const int n = sp.n, M = n / 2, L = 2 * sp.nxc, full = L / W * W;
  if (ky1 < 0) ky1 = n;
  const index_t ws = (L + W - 1) / W * W, ds = 4 * sp.cplane;  // two planes of reals
  T *minv = scratch, *cp = minv + M * ws, *z = cp + M * ws, *b = z + M * ws;
  const T scale = T(4) * h * h / (T(n) * T(n));
  auto cf = [&](int, int l) { return std::make_tuple(vec<T>(T(1)), load_a(b + l), vec<T>(T(1))); };
  for (int ky = ky0; ky < ky1; ++ky) {
    for (int l = 0; l < full; ++l) b[l] = -(T(2) + T(4) * xy_symbol<T>(l / 2, ky, n));
    lanes_factor(M, full, cf, minv, cp, z, ws);
    // On rows ky = 0, n/2 the columns kx = 0, n/2 are null modes: x_0 := 0, then zero mean.
    const bool null_row = ky == 0 || 2 * ky == n;
    const int null_lanes[4] = {0, 1, n, n + 1};
    for (int q = 0; null_row && q < 4; ++q)
      if (null_lanes[q] < full) z[null_lanes[q]] = T(0);
    for (int parity = 0; parity < 2; ++parity) {
      T* d = reinterpret_cast<T*>(sp.plane(parity)) + 2 * index_t(ky) * sp.nxc;
      for (int m = 0; m < M; ++m)
        for (int l = 0; l < full; l += W)
          store(d + m * ds + l, load(d + m * ds + l) * vec<T>(scale));
      lanes_solve(M, full, cf, minv, cp, z, ws, &d, 1, ds);
      for (int q = 0; null_row && q < 4; ++q) {  // gauge: zero mean on the sub-lattice
        const int l = null_lanes[q];
        if (l >= full) continue;
        T mean = 0;
        for (int m = 0; m < M; ++m) mean += d[m * ds + l] / T(M);
        for (int m = 0; m < M; ++m) d[m * ds + l] -= mean;
      }
      for (int kx = full / 2; kx < sp.nxc; ++kx)
        ref::zsolve_mode(sp, kx, ky, parity, h, scratch + 3 * M * ws + ws);
    }
  }
}

}  // namespace simd

// Owns the FFTW plans (made once) and the spectrum. solve() leaves p with zero mean on each of
// the 8 parity sub-lattices (the null space of D.G).
template <class T>
class fourier_toeplitz {
 public:
  using api = fftw_api<T>;
  // simd: the z-solves by simd::zsolve (lanes over Fourier modes), else ref::zsolve. threads:
  // the callers of zsolve at once (scratch each). Reproducible plans: see plane_plan.
  fourier_toeplitz(const grid_shape& g, T h, bool simd = false, int threads = 1)
      : g_(g), h_(h), simd_(simd), sp_(g.n) {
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
    for (int k = k0; k < k1; ++k) api::r2c(fwd_, const_cast<T*>(rhs) + k * g_.sz, sp_.plane(k));
  }
  // Rows ky0 <= ky < ky1 of the spectrum, with caller t's scratch (t < threads).
  void zsolve(int ky0, int ky1, int t = 0) {
    if (simd_)
      simd::zsolve(sp_, h_, scratch_[t].data(), ky0, ky1);
    else
      ref::zsolve(sp_, h_, scratch_[t].data(), ky0, ky1);
  }
  // 2D c2r of planes k0 <= k < k1 into p (destroys those planes of the spectrum).
  void inverse(T* p, int k0, int k1) {
    for (int k = k0; k < k1; ++k) api::c2r(inv_, sp_.plane(k), p + k * g_.sz);
  }
  void solve(const T* rhs, T* p) {
    forward(rhs, 0, g_.n);
    zsolve(0, g_.n);
    inverse(p, 0, g_.n);
  }
  spectrum<T>& spec() { return sp_; }

 private:
  grid_shape g_;
  T h_;
  bool simd_;
  spectrum<T> sp_;
  std::vector<aligned_vector<T>> scratch_;
  typename api::plan fwd_, inv_;
};

}  // namespace ff
