// The streamed pass's plane kernels against the whole-lattice kernels of the phases schedule,
// bit for bit: the ADI z-lines plane by plane (zsweep.hpp), the Poisson z-systems plane by plane
// (zsolve_planes.hpp), the x-sweep out of place, the gradient from a ring of pressure planes.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "kernels/fourier_toeplitz.hpp"
#include "kernels/stencil.hpp"
#include "kernels/zsolve_planes.hpp"
#include "kernels/zsweep.hpp"

namespace {
using namespace ff;

template <class T>
void fill(vec_field<T>& u, std::mt19937& r, double lo, double hi) {
  std::uniform_real_distribution<double> d(lo, hi);
  for (auto& c : u.c)
    for (auto& v : c) v = T(d(r));
}

template <class T>
bool same(const vec_field<T>& a, const vec_field<T>& b) {
  for (int c = 0; c < 3; ++c)
    if (std::memcmp(a.c[c].data(), b.c[c].data(), a.c[c].size() * sizeof(T))) return false;
  return true;
}

// The z-sweep of (50) as the streamed passes run it: forward plane by plane, x_0, then back.
template <class T>
void zsweep_by_planes(bool simd, const adi_coeffs<T>& cf, const T* conv, vec_field<T>& u) {
  const grid_shape& g = u.g;
  const int n = g.n;
  vec_field<T> cz(g);  // cp, z
  std::vector<aligned_vector<T>> acc(5, aligned_vector<T>(g.sz)), y(3, aligned_vector<T>(g.sz));
  auto zp = [&](int m) {
    return zplanes<T>{
        {u[0] + m * g.sz, u[1] + m * g.sz, u[2] + m * g.sz}, cz[0] + m * g.sz, cz[1] + m * g.sz};
  };
  const zsums<T> s{{acc[0].data(), acc[1].data(), acc[2].data(), acc[3].data(), acc[4].data()}};
  const int W = simd::width<T>;
  const zlanes all{0, n, 0, simd ? (n + W - 1) / W * W : n};
  for (int m = 1; m < n; ++m)
    (simd ? simd::zsweep_forward<T> : ref::zsweep_forward<T>)(cf, m, n, g, conv + m * g.sz, zp(m),
                                                              zp(m - 1), s, all);
  T* d0[3] = {u[0], u[1], u[2]};
  (simd ? simd::zsweep_x0<T> : ref::zsweep_x0<T>)(cf, n, g, conv, d0, zp(n - 1), s, all);
  std::vector<aligned_vector<T>> x0(3, aligned_vector<T>(g.sz));
  for (int c = 0; c < 3; ++c) std::copy(u[c], u[c] + g.sz, x0[c].begin());
  T *yp[3] = {y[0].data(), y[1].data(), y[2].data()},
    *xp[3] = {x0[0].data(), x0[1].data(), x0[2].data()};
  for (int m = n - 1; m >= 1; --m)
    (simd ? simd::zsweep_back<T>
          : ref::zsweep_back<T>)(m, n, g, zp(m), m + 1 < n ? cz[1] + (m + 1) * g.sz : nullptr, yp,
                                 xp, all);
}

template <class T>
void check_zsweep(int n) {
  std::mt19937 r(n);
  const grid_shape g = make_shape<T>(n);
  vec_field<T> u(g), conv(g);
  fill(u, r, -1, 1), fill(conv, r, -0.5, 0.5);
  const adi_coeffs<T> cf{T(0.7), T(0.3)};
  for (bool simd : {false, true}) {
    vec_field<T> a = u, b = u;
    aligned_vector<T> scratch(adi_scratch_size<T>(n));
    if (simd)
      simd::adi_sweep(2, cf, conv[2], view(a), scratch.data());
    else
      ref::adi_sweep(2, cf, conv[2], view(a), scratch.data());
    zsweep_by_planes(simd, cf, conv[2], b);
    EXPECT_TRUE(same(a, b)) << "n " << n << " simd " << simd;
    EXPECT_FALSE(same(a, u));
  }
}

TEST(ZPlanes, ZSweepByPlanesIsTheZSweep) {
  for (int n : {8, 24, 37}) check_zsweep<double>(n), check_zsweep<float>(n);
}

// The Poisson z-solves as passes 2 and 3 run them: planes from the top down, then up, the
// factor's tables made plane by plane, the null modes gauged on the side.
template <class T>
void check_zsolve(int n, bool simd) {
  std::mt19937 r(40 + n);
  std::uniform_real_distribution<double> d(-1, 1);
  spectrum<T> a(n), b(n);
  for (auto& c : a.c) c = std::complex<T>(T(d(r)), T(d(r)));
  b.c = a.c;
  zsystem<T> zs(n, T(1) / T(n));
  aligned_vector<T> scratch(simd::zsolve_scratch_size<T>(n));
  (simd ? simd::zsolve<T> : ref::zsolve<T>)(a, zs, scratch.data(), 0, -1);
  const size_t N = size_t(n) * zs.ld;
  std::vector<aligned_vector<T>> tmi(zs.M, aligned_vector<T>(N)), tz = tmi;
  zsolve_tables(
      zs,
      [&](int e, const T* mi, const T* z) {
        std::copy(mi, mi + N, tmi[e].begin()), std::copy(z, z + N, tz[e].begin());
      },
      [&](int e, int which) -> const T* { return (which ? tz : tmi)[e].data(); });
  zsolve_state<T> st[2] = {zsolve_state<T>(zs), zsolve_state<T>(zs)};
  std::vector<std::array<T, 8>> down[2] = {std::vector<std::array<T, 8>>(zs.M),
                                           std::vector<std::array<T, 8>>(zs.M)};
  const auto lanes = null_lanes(zs);
  for (int P = n - 1; P >= 0; --P) {  // pass 2
    const int m = P / 2, e = m == 0 ? 0 : zs.M - m;
    (simd ? simd::zsolve_down<T>
          : ref::zsolve_down<T>)(zs, e, b.reals(P), e >= 2 ? b.reals(P + 2) : nullptr, st[P % 2]);
    for (int i = 0; i < 8; ++i) down[P % 2][m][i] = b.reals(P)[lanes[i]];
  }
  std::vector<aligned_vector<T>> x0(2, aligned_vector<T>(2 * size_t(n) * zs.nxc)), y = x0;
  for (int p = 0; p < 2; ++p) {
    (simd ? simd::zsolve_x0<T> : ref::zsolve_x0<T>)(zs, b.reals(p), b.reals(p + 2), st[p],
                                                    x0[p].data());
    zsolve_null(zs, down[p], st[p]);
  }
  for (int P = 0; P < n; ++P) {  // pass 3
    const int p = P % 2, m = P / 2;
    if (m == 0)
      std::copy(x0[p].begin(), x0[p].end(), b.reals(P));
    else
      (simd ? simd::zsolve_up<T> : ref::zsolve_up<T>)(zs, zs.M - m, b.reals(P), y[p].data(),
                                                      x0[p].data(), tmi[zs.M - m].data(),
                                                      tz[zs.M - m].data());
    for (int i = 0; i < 8; ++i) b.reals(P)[lanes[i]] = down[p][m][i];
  }
  for (int k = 0; k < n; ++k)
    for (index_t q = 0; q < index_t(n) * zs.nxc; ++q)
      ASSERT_EQ(a.plane(k)[q], b.plane(k)[q])
          << "n " << n << " simd " << simd << " plane " << k << " " << q;
}

TEST(ZPlanes, PoissonByPlanesIsTheZSolve) {
  for (int n : {8, 14, 24, 64})
    for (bool simd : {false, true}) check_zsolve<double>(n, simd), check_zsolve<float>(n, simd);
}

// The x-sweep from other right-hand sides (u^n where nothing was spread) into u, and the
// gradient from a ring of 8 pressure planes: as in place, and from the whole lattice.
TEST(ZPlanes, OutOfPlaceSweepAndRingGradient) {
  const int n = 24;
  std::mt19937 r(8);
  const grid_shape g = make_shape<double>(n);
  vec_field<double> u(g), conv(g), out(g);
  fill(u, r, -1, 1), fill(conv, r, -0.5, 0.5);
  vec_field<double> a = u;
  aligned_vector<double> scratch(adi_scratch_size<double>(n));
  const adi_coeffs<double> cf{0.6, 0.2};
  simd::adi_sweep(0, cf, conv[0], view(a), scratch.data());
  for (int k = 0; k < n; ++k) {
    const double* in[3] = {u[0] + k * g.sz, u[1] + k * g.sz, u[2] + k * g.sz};
    double* o[3] = {out[0] + k * g.sz, out[1] + k * g.sz, out[2] + k * g.sz};
    simd::adi_plane_x(cf, n, g.sy, conv[0] + k * g.sz, in, o, scratch.data());
  }
  EXPECT_TRUE(same(a, out));
  scalar_field<double> p(g);
  std::uniform_real_distribution<double> d(-1, 1);
  for (auto& v : p.v) v = d(r);
  const grid_shape ring = ring_shape(g, 8);
  aligned_vector<double> pr(ring.size());
  vec_field<double> b = u, c = u;
  for (int k = 0; k < n; ++k) {
    for (int kk : {k - 1, k, k + 1})
      std::copy(p.data() + wrap(kk, n) * g.sz, p.data() + (wrap(kk, n) + 1) * g.sz,
                pr.data() + ring.slot(wrap(kk, n)));
    simd::grad_correct(pr.data(), 1.0 / n, 0.3, view(b), k, k + 1, &ring);
  }
  simd::grad_correct(p.data(), 1.0 / n, 0.3, view(c));
  EXPECT_TRUE(same(b, c));
  EXPECT_FALSE(same(b, u));
}

}  // namespace
