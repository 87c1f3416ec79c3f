// The vector potential of the divergence-free interaction (kernels/divfree.hpp), spectrally:
// A = M u with M^ = i k x / |k|^2 (the potential whose curl is u's solenoidal part), and M
// itself for spreading, M being symmetric (M^T = M: f = M g). The Nyquist and mean modes are
// dropped (the mean velocity is carried apart). A central-difference potential (D.D)^-1 D x u
// inverts D's near-null modes at k h ~ pi and made the step unstable (docs/volume.md).
// 2D r2c of each z-plane (the Poisson solve's plans), then per Fourier column (kx, ky) a 1D
// transform along z, the symbol, and back: the same arithmetic for any split of planes or rows.
#pragma once
#include <cmath>
#include <mutex>
#include <vector>

#include "kernels/fftw.hpp"
#include "kernels/poisson.hpp"

namespace ff::ref {

// One column (kx, ky) of the three components' z-spectra (b[c][kz], kz < n) times M^, and the
// 1 / n^3 of the unnormalized transforms.
template <class T>
void potential_symbol(int kx, int ky, int n, std::complex<T>* const b[3]) {
  const auto wave = [n](int k) { return 2 * M_PI * (2 * k < n ? k : k - n); };
  const bool nyq = 2 * kx == n || 2 * ky == n;
  const double kxy[2] = {wave(kx), wave(ky)}, s = 1.0 / (double(n) * n * n);
  for (int kz = 0; kz < n; ++kz) {
    const double k[3] = {kxy[0], kxy[1], wave(kz)}, k2 = k[0] * k[0] + k[1] * k[1] + k[2] * k[2];
    const std::complex<double> u[3] = {b[0][kz], b[1][kz], b[2][kz]};
    if (nyq || 2 * kz == n || k2 == 0) {
      for (int c = 0; c < 3; ++c) b[c][kz] = 0;
      continue;
    }
    const std::complex<double> i(0, s / k2);  // i k x u / |k|^2
    b[0][kz] = std::complex<T>(i * (k[1] * u[2] - k[2] * u[1]));
    b[1][kz] = std::complex<T>(i * (k[2] * u[0] - k[0] * u[2]));
    b[2][kz] = std::complex<T>(i * (k[0] * u[1] - k[1] * u[0]));
  }
}

}  // namespace ff::ref

namespace ff {

template <class T>
class vector_potential {
 public:
  using api = fftw_api<T>;
  vector_potential(const grid_shape& g, int threads) : g_(g), nxc_(g.n / 2 + 1) {
    for (auto& s : sp_) s = spectrum<T>(g.n);
    for (int t = 0; t < 3 * threads; ++t) buf_.emplace_back(g.n);  // 3 columns a caller
    aligned_vector<T> plane(g.sz);
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    fwd_ = plane_plan(g.n, int(g.sy), plane.data(), sp_[0].plane(0), true);
    inv_ = plane_plan(g.n, int(g.sy), plane.data(), sp_[0].plane(0), false);
    zf_ = api::plan_line(g.n, buf_[0].data(), FFTW_FORWARD);
    zb_ = api::plan_line(g.n, buf_[0].data(), FFTW_BACKWARD);
  }
  ~vector_potential() {
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    for (auto p : {fwd_, inv_, zf_, zb_}) api::destroy(p);
  }
  vector_potential(const vector_potential&) = delete;
  vector_potential& operator=(const vector_potential&) = delete;

  // out = M in in three phases, each on the caller's share: planes, spectrum rows ky (with
  // caller t's buffer), planes. out may be in.
  void forward(const vec_view<const T>& in, int k0, int k1) {
    for (int c = 0; c < 3; ++c)
      for (int k = k0; k < k1; ++k)
        api::r2c(fwd_, const_cast<T*>(in.c[c] + g_.slot(k)), sp_[c].plane(k));
  }
  void columns(int ky0, int ky1, int t) {
    std::complex<T>* b[3] = {buf_[3 * t].data(), buf_[3 * t + 1].data(), buf_[3 * t + 2].data()};
    for (int ky = ky0; ky < ky1; ++ky)
      for (int kx = 0; kx < nxc_; ++kx) {
        const index_t q = index_t(ky) * nxc_ + kx;
        for (int c = 0; c < 3; ++c) {
          for (int k = 0; k < g_.n; ++k) b[c][k] = sp_[c].plane(k)[q];
          api::dft(zf_, b[c]);
        }
        ref::potential_symbol(kx, ky, g_.n, b);
        for (int c = 0; c < 3; ++c) {
          api::dft(zb_, b[c]);
          for (int k = 0; k < g_.n; ++k) sp_[c].plane(k)[q] = b[c][k];
        }
      }
  }
  void inverse(const vec_view<T>& out, int k0, int k1) {
    for (int c = 0; c < 3; ++c)
      for (int k = k0; k < k1; ++k) api::c2r(inv_, sp_[c].plane(k), out.c[c] + g_.slot(k));
  }

 private:
  grid_shape g_;
  int nxc_;
  spectrum<T> sp_[3];
  std::vector<aligned_vector<std::complex<T>>> buf_;
  typename api::plan fwd_, inv_, zf_, zb_;
};

}  // namespace ff
