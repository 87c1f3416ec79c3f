// The streamed step's way up (pass 3), plane by plane: the Poisson back substitution and inverse
// FFT of plane P, the gradient (51) of the planes whose pressure neighbours are known, the
// diagnostics of each final plane, and the markers interpolated as soon as the planes of their
// boxes are final: (54) at X^n, the move to X^{n+1}, and (45) at X^{n+1} for the next step. Also
// what is read of the state between steps (energy, divergence, planes).
#pragma once
#include <algorithm>
#include <vector>

#include "solver/step/streamed_lattice.hpp"

namespace ff {

template <class T>
class streamed_interp : public streamed_lattice<T> {
  using L = streamed_lattice<T>;

 public:
  using L::L;

  // The energy sum |u|^2 and the max of |u|^2 and of |D.u| of u^n, plane by plane (the
  // diagnostics of the last pass, or a pass over the store).
  void energy_planes(std::vector<double>& sum, std::vector<double>& max) {
    if (!this->diag_valid_) measure_store(false);
    sum = this->ke_, max = this->umax_;
  }
  void divergence_planes(std::vector<double>& sum, std::vector<double>& max) {
    if (!this->diag_valid_ || !this->div_valid_) measure_store(true);
    sum.assign(this->g_.n, 0), max = this->div_;
  }
  void want(bool energy, bool divergence, bool pressure) {
    this->want_energy_ = energy, this->want_div_ = divergence, this->want_p_ = pressure;
  }
  // A copy of plane K of velocity component c (or of the pressure, c = 3), g.sz values.
  void read_plane(int c, int K, T* out) {
    this->st_.read(c < 3 ? this->ur_[c] : this->pr_, K, out);
  }
  // The velocity as lattice arrays (a store in memory only).
  vec_view<T> velocity() {
    if (this->st_.files()) throw std::logic_error("the velocity of a plane store in files");
    return {this->g_,
            {L::plane(this->ur_[0], 0), L::plane(this->ur_[1], 0), L::plane(this->ur_[2], 0)}};
  }
  void write_plane(int c, int K, const T* in) { this->st_.write(this->ur_[c], K, in); }

 protected:
  // Plane P's Poisson back substitution (worker P % 2, its sub-lattice's planes in order).
  void solve_up(int P) {
    if (omp_get_thread_num() != this->worker(P)) return;
    auto& zs = this->zs_;
    const int p = P % 2, m = P / 2;
    T* r = this->reals(P);
    if (m == 0)
      std::copy(this->zx0_[p].begin(), this->zx0_[p].end(), r);
    else {
      const int e = zs.M - m;
      const T *mi = L::plane(this->tmi_, e), *z = L::plane(this->tz_, e);
      (this->cfg_.simd ? simd::zsolve_up<T> : ref::zsolve_up<T>)(zs, e, r, this->zy_[p].data(),
                                                                 this->zx0_[p].data(), mi, z);
    }
    const auto lanes = null_lanes(zs);
    for (int i = 0; i < 8; ++i) r[lanes[i]] = this->down_[p][m][i];
  }
  // Plane P's inverse FFT into the window's pressure (any thread).
  void inverse(int P) {
    T* pp = this->wpressure(P);
    this->ft_.inverse_plane(reinterpret_cast<std::complex<T>*>(this->reals(P)), pp);
    if (this->want_p_) std::copy(pp, pp + this->g_.sz, L::plane(this->pr_, P));
    if (P < 2) std::copy(pp, pp + this->g_.sz, this->pseam_[P].data());
  }
  void restore_seam() {  // p of planes 0, 1 back in their ring slots, for the gradients of n-1, 0
    for (int P = 0; P < 2; ++P)
      std::copy(this->pseam_[P].begin(), this->pseam_[P].end(), this->wpressure(P));
  }
  // (51): u^{n+1} = u*** - dt/rho G p on plane P, then its energy.
  void gradient(int P) {
    const T scale = T(this->cfg_.dt / this->cfg_.rho);
    const T* p = this->wpressure(0);  // the window's ring of pressure planes
    const vec_view<T> u = L::view(this->uw_);
    const grid_shape pg = ring_shape(this->g_, this->bw_);
    if (this->cfg_.simd)
      simd::grad_correct(p, this->h_, scale, u, P, P + 1, &pg);
    else
      ref::grad_correct(p, this->h_, scale, u, P, P + 1, &pg);
    if (!this->want_energy_) return;
    const auto& g = this->gr_;
    double s = 0, mx = 0;
    const T *u0 = L::plane(this->uw_[0], P), *u1 = L::plane(this->uw_[1], P),
            *u2 = L::plane(this->uw_[2], P);
    for (int j = 0; j < g.n; ++j)
      for (int i = 0; i < g.n; ++i) {
        const index_t q = i + g.sy * j;
        const double v = double(u0[q]) * u0[q] + double(u1[q]) * u1[q] + double(u2[q]) * u2[q];
        s += v, mx = std::max(mx, v);
      }
    this->ke_[P] = s, this->umax_[P] = mx;
  }
  // max |D.u| of plane P of the arrays a (their planes P - 1 .. P + 1 final), scale 1.
  void measure_div(const std::array<int, 3>& a, int P, T* buf) {
    const auto& g = this->gr_;
    (this->cfg_.simd ? simd::divergence<T> : ref::divergence<T>)(L::cview(a), this->h_, T(1),
                                                                 buf - g.slot(P), P, P + 1);
    double mx = 0;
    for (int j = 0; j < g.n; ++j)
      for (int i = 0; i < g.n; ++i) mx = std::max(mx, double(std::abs(buf[i + g.sy * j])));
    this->div_[P] = mx;
  }
  // The diagnostics of u^n from the store, plane by plane (between steps).
  void measure_store(bool div) {
    const int n = this->g_.n;
    aligned_vector<T> buf(this->g_.sz);
    const auto& a = this->ur_;
    for (int P = 0; P < n; ++P) {
      for (int d = -1; d <= 1; ++d) L::need_u(a, P + d);
      const T *u0 = L::plane(a[0], P), *u1 = L::plane(a[1], P), *u2 = L::plane(a[2], P);
      double s = 0, mx = 0;
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const index_t q = i + this->g_.sy * j;
          const double v = double(u0[q]) * u0[q] + double(u1[q]) * u1[q] + double(u2[q]) * u2[q];
          s += v, mx = std::max(mx, v);
        }
      this->ke_[P] = s, this->umax_[P] = mx;
      if (div) measure_div(a, P, buf.data());
    }
    this->diag_valid_ = true, this->div_valid_ = div;
  }

  // Interpolation as the planes become final. The markers of plane indices k0 .. k1 (a
  // contiguous range of the sorted list), each thread its share.
  std::pair<int, int> markers_of(const ib_fibers<T>& fib, int k0, int k1) const {
    const auto& ms = fib.markers().sorted;
    return {ms.plane_begin(k0), ms.plane_end(k1)};
  }
  // (54) and the move to X^{n+1} of markers [m0, m1) (this thread's share).
  void interp_54(ib_fibers<T>& fib, int m0, int m1) {
    const auto [a, b] = share(m1 - m0, omp_get_thread_num(), omp_get_num_threads());
    if (b <= a) return;
    fib.interpolate(L::cview(this->uw_), m0 + a, b - a);
    fib.markers().advance(this->dt_, m0 + a, m0 + b);
  }
  // (45) at X^{n+1} of markers [m0, m1) whose boxes lie in the final, resident planes [lo, hi];
  // the others are left for the end (deferred_, in order).
  void interp_45(ib_fibers<T>& fib, int m0, int m1, int lo, int hi) {
    const auto [a, b] = share(m1 - m0, omp_get_thread_num(), omp_get_num_threads());
    const auto& mk = fib.mk;
    const int n = this->g_.n;
    int run = m0 + a;
    std::vector<int>& later = defer_[omp_get_thread_num()];
    for (int m = m0 + a; m <= m0 + b; ++m) {
      const int k = m < m0 + b ? ref::plane_index(mk.z[m], this->h_, n) : -100;
      const bool ok = m < m0 + b && k - 1 >= lo && k + 2 <= hi;
      if (ok) continue;
      if (m > run) fib.interpolate(L::cview(this->uw_), run, m - run);
      if (m < m0 + b) later.push_back(m);
      run = m + 1;
    }
  }
  // After the last block: the markers left, each run of one plane index with its planes: (54)
  // of the indices outside 2 .. k54, (45) of those outside 2 .. k45 and of the deferred.
  void interp_rest(ib_fibers<T>& fib, int k54, int k45) {
    const int n = this->g_.n;
    auto& mk = fib.mk;
    const auto& ms = fib.markers().sorted;
    if (omp_get_thread_num() != 0) return;
    for (int k = 0; k < n; ++k) {  // (54): the indices not done on the way up
      if (k >= 2 && k <= k54) continue;
      const int m0 = ms.plane_begin(k), m1 = ms.plane_end(k);
      if (m1 <= m0) continue;
      L::io_now([&] { L::window_interp(k, k); });
      fib.interpolate(L::cview(this->uw_), m0, m1 - m0);
      fib.markers().advance(this->dt_, m0, m1);
    }
    for (int k = 0; k < n; ++k)
      if (k < 2 || k > k45)
        for (int m = ms.plane_begin(k); m < ms.plane_end(k); ++m) rest_.push_back(m);
    for (auto& d : defer_) rest_.insert(rest_.end(), d.begin(), d.end()), d.clear();
    for (size_t i = 0; i < rest_.size();) {  // (45): runs of markers of one plane index
      const int k = ref::plane_index(mk.z[rest_[i]], this->h_, n);
      size_t j = i + 1;
      while (j < rest_.size() && rest_[j] == rest_[j - 1] + 1 &&
             ref::plane_index(mk.z[rest_[j]], this->h_, n) == k)
        ++j;
      L::io_now([&] { L::window_interp(k, k); });
      fib.interpolate(L::cview(this->uw_), rest_[i], int(j - i));
      i = j;
    }
    rest_.clear();
  }

  std::vector<std::vector<int>> defer_;  // per thread: markers whose (45) waits for the end
  std::vector<int> rest_;
};

}  // namespace ff
