// The vector potential of the divergence-free interaction (kernels/divfree.hpp), spectrally:
// A = M u with M^ = i k x / |k|^2 (the potential whose curl is u's solenoidal part), and M
// itself for spreading, M being symmetric (M^T = M: f = M g). The Nyquist and mean modes are
// dropped (the mean velocity is carried apart). A central-difference potential (D.D)^-1 D x u
// inverts D's near-null modes at k h ~ pi and made the step unstable (docs/volume.md).
// 2D r2c of each z-plane (the Poisson solve's plans), then per spectrum row ky the 1D transforms
// of its z-columns (one strided FFTW plan), the symbol, and back: the same arithmetic for any
// split of planes or rows.
#pragma once
#include <cmath>
#include <mutex>
#include <vector>

#include "kernels/fftw.hpp"
#include "kernels/poisson.hpp"
#include "kernels/simd.hpp"

namespace ff::ref {

// Row ky of plane kz of the three components' spectra (b[c][kx], kx < n/2 + 1, transformed
// along x, y and z) times M^, and the 1 / n^3 of the unnormalized transforms.
template <class T>
void potential_symbol(int ky, int kz, int n, std::complex<T>* const b[3]) {
  const auto wave = [n](int k) { return 2 * M_PI * (2 * k < n ? k : k - n); };
  const double s = 1.0 / (double(n) * n * n), wy = wave(ky), wz = wave(kz);
  const bool nyq = 2 * ky == n || 2 * kz == n;
  for (int kx = 0; kx <= n / 2; ++kx) {
    const double k[3] = {wave(kx), wy, wz}, k2 = k[0] * k[0] + k[1] * k[1] + k[2] * k[2];
    const std::complex<double> u[3] = {b[0][kx], b[1][kx], b[2][kx]};
    if (nyq || 2 * kx == n || k2 == 0) {
      for (int c = 0; c < 3; ++c) b[c][kx] = 0;
      continue;
    }
    const double c = s / k2;  // i c (k x u), by its real and imaginary parts
    const std::complex<double> v[3] = {k[1] * u[2] - k[2] * u[1], k[2] * u[0] - k[0] * u[2],
                                       k[0] * u[1] - k[1] * u[0]};
    for (int d = 0; d < 3; ++d) b[d][kx] = std::complex<T>(T(-c * v[d].imag()), T(c * v[d].real()));
  }
}

}  // namespace ff::ref

namespace ff::simd {

// Same contract as ref::potential_symbol, in T, W = complex lanes of kx at once.
template <class T>
void potential_symbol(int ky, int kz, int n, std::complex<T>* const b[3]) {
  using C = xsimd::batch<std::complex<T>>;
  using R = xsimd::batch<T>;
  constexpr int W = int(C::size);
  const int nxc = n / 2 + 1, full = (nxc - 1) / W * W;  // kx = n/2 (Nyquist) in the tail
  if (2 * ky == n || 2 * kz == n || full == 0) return ref::potential_symbol(ky, kz, n, b);
  const auto wave = [n](int k) { return T(2 * M_PI * (2 * k < n ? k : k - n)); };
  const T wy = wave(ky), wz = wave(kz), s = T(1.0 / (double(n) * n * n));
  alignas(64) T lane[W];
  for (int l = 0; l < W; ++l) lane[l] = T(l);
  const R two_pi(T(2 * M_PI)), zero(T(0)), yz(wy * wy + wz * wz);
  for (int kx = 0; kx < full; kx += W) {
    const R k0 = two_pi * (R::load_aligned(lane) + R(T(kx))), k2 = k0 * k0 + yz;
    const R c = xsimd::select(k2 > zero, R(s) / xsimd::select(k2 > zero, k2, R(T(1))), zero);
    const C u0 = C::load_unaligned(b[0] + kx), u1 = C::load_unaligned(b[1] + kx),
            u2 = C::load_unaligned(b[2] + kx);
    const C v[3] = {C(R(wy), zero) * u2 - C(R(wz), zero) * u1,
                    C(R(wz), zero) * u0 - C(k0, zero) * u2, C(k0, zero) * u1 - C(R(wy), zero) * u0};
    for (int d = 0; d < 3; ++d) {  // i c v
      const C w = C(-c * xsimd::imag(v[d]), c * xsimd::real(v[d]));
      w.store_unaligned(b[d] + kx);
    }
  }
  std::complex<T>* t[3] = {b[0] + full, b[1] + full, b[2] + full};
  for (int kx = full; kx < nxc; ++kx) {  // the tail (Nyquist included), as ref::
    const T kk = wave(kx), k2 = kk * kk + wy * wy + wz * wz;
    const std::complex<T> u[3] = {t[0][kx - full], t[1][kx - full], t[2][kx - full]};
    const bool z = 2 * kx == n;
    const T c = z ? T(0) : s / k2;
    const std::complex<T> v[3] = {wy * u[2] - wz * u[1], wz * u[0] - kk * u[2],
                                  kk * u[1] - wy * u[0]};
    for (int d = 0; d < 3; ++d)
      t[d][kx - full] = std::complex<T>(-c * v[d].imag(), c * v[d].real());
  }
}

}  // namespace ff::simd

namespace ff {

template <class T>
class vector_potential {
 public:
  using api = fftw_api<T>;
  // simd: the symbol by simd::potential_symbol, else ref::; threads: the callers of columns().
  // A slab of planes [k0, k1) (k1 >= 0, fewer than n): the spectra of its planes, and its rows
  // [k0, k1) of every plane, which the caller fills and empties by transposes (rows()).
  explicit vector_potential(const grid_shape& g, bool simd = false, int threads = 1, int k0 = 0,
                            int k1 = -1)
      : g_(g),
        nxc_(g.n / 2 + 1),
        simd_(simd),
        kb_(split(g, k0, k1) ? k0 : 0),
        col_(threads),
        buf_(threads) {
    for (auto& s : sp_) s = split(g, k0, k1) ? spectrum<T>(g.n, k1 - k0) : spectrum<T>(g.n);
    if (split(g, k0, k1))
      for (auto& r : rows_) r = spectrum<T>(g.n, -1, k0, k1 - k0);
    for (auto& c : col_) c.assign(std::size_t(3) * g.n * nxc_, std::complex<T>(0));
    for (auto& b : buf_) b.assign(g.sz, T(0));
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    fwd_ = plane_plan(g.n, int(g.sy), buf_[0].data(), sp_[0].plane(0), true);
    inv_ = plane_plan(g.n, int(g.sy), buf_[0].data(), sp_[0].plane(0), false);
    zf_ = column_plan<T>(g.n, nxc_, nxc_, col_[0].data(), FFTW_FORWARD);
    zb_ = column_plan<T>(g.n, nxc_, nxc_, col_[0].data(), FFTW_BACKWARD);
  }
  ~vector_potential() {
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    for (auto p : {fwd_, inv_, zf_, zb_}) api::destroy(p);
  }
  vector_potential(const vector_potential&) = delete;
  static bool split(const grid_shape& g, int k0, int k1) { return k1 >= 0 && k1 - k0 < g.n; }
  vector_potential& operator=(const vector_potential&) = delete;

  // out = M in in three phases, each on the caller's share: planes, spectrum rows ky, planes.
  // out may be in.
  void forward(const vec_view<const T>& in, int k0, int k1) {
    for (int c = 0; c < 3; ++c)
      for (int k = k0; k < k1; ++k)
        api::r2c(fwd_, const_cast<T*>(in.c[c] + g_.slot(k)), sp_[c].plane(k - kb_));
  }
  // After forward(): the sum of component c over plane k's nodes, its (0, 0) coefficient.
  T plane_sum(int c, int k) { return sp_[c].plane(k - kb_)[0].real(); }
  // Component c's spectrum of the planes, and (MPI) of the rows.
  spectrum<T>& planes(int c) { return sp_[c]; }
  spectrum<T>& rows(int c) { return rows_[c]; }
  // Rows [ky0, ky1) on thread t: row ky of every plane, a component at a time, into a
  // contiguous block (kz, kx), its z-transforms, the symbol, back, and out again. The block's
  // plan is the same whatever holds the rows (a whole spectrum or an MPI rank's rows), and a
  // row's three blocks stay in L2.
  void columns(int ky0, int ky1, int t = 0) {
    std::complex<T>* col = col_[t].data();
    const int n = g_.n;
    spectrum<T>* src = rows_[0].n ? rows_ : sp_;  // (MPI: the rows, from row rows_.ky0)
    for (int ky = ky0; ky < ky1; ++ky) {
      const index_t q = index_t(ky - src[0].ky0) * nxc_;
      for (int c = 0; c < 3; ++c) {
        std::complex<T>* b = col + std::size_t(c) * n * nxc_;
        for (int kz = 0; kz < n; ++kz)
          std::copy(src[c].plane(kz) + q, src[c].plane(kz) + q + nxc_, b + std::size_t(kz) * nxc_);
        api::dft(zf_, b);
      }
      for (int kz = 0; kz < n; ++kz) {
        std::complex<T>* b[3] = {col + std::size_t(kz) * nxc_, col + std::size_t(n + kz) * nxc_,
                                 col + std::size_t(2 * n + kz) * nxc_};
        simd_ ? simd::potential_symbol(ky, kz, n, b) : ref::potential_symbol(ky, kz, n, b);
      }
      for (int c = 0; c < 3; ++c) {
        std::complex<T>* b = col + std::size_t(c) * n * nxc_;
        api::dft(zb_, b);
        for (int kz = 0; kz < n; ++kz)
          std::copy(b + std::size_t(kz) * nxc_, b + std::size_t(kz + 1) * nxc_,
                    src[c].plane(kz) + q);
      }
    }
  }
  // out = M in; or (add given) out += M in + add[c] at the nodes, each plane through thread t's
  // buffer while in cache (spreading's w += M g + sum f: no pass over a whole M g).
  void inverse(const vec_view<T>& out, int k0, int k1, int t = 0, const T* add = nullptr) {
    for (int c = 0; c < 3; ++c)
      for (int k = k0; k < k1; ++k) {
        T* o = out.c[c] + g_.slot(k);
        if (!add) {
          api::c2r(inv_, sp_[c].plane(k - kb_), o);
          continue;
        }
        T* b = buf_[t].data();
        api::c2r(inv_, sp_[c].plane(k - kb_), b);
        for (int j = 0; j < g_.n; ++j)
          for (index_t q = g_.sy * j; q < g_.sy * j + g_.n; ++q) o[q] += b[q] + add[c];
      }
  }

 private:
  grid_shape g_;
  int nxc_;
  bool simd_;
  int kb_;  // the first plane held (MPI)
  spectrum<T> sp_[3], rows_[3];
  std::vector<aligned_vector<std::complex<T>>> col_;  // per thread: a row's three blocks
  std::vector<aligned_vector<T>> buf_;                // per thread: a plane (inverse's add)
  typename api::plan fwd_, inv_, zf_, zb_;
};

}  // namespace ff
