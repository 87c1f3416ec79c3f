// The streamed pass's z-lines kernels plane by plane over an N^3 lattice: the ADI z-sweep (50)
// forward then back (BM_ZsweepPlanes; BM_Adi axis 2 is the same sweep line by line), and the
// Poisson z-systems (53) down then up (BM_ZsolvePlanes; BM_Zsolve row by row).
#include <benchmark/benchmark.h>

#include "bench/bench_util.hpp"
#include "kernels/zsolve_planes.hpp"
#include "kernels/zsweep.hpp"

template <class T, bool Simd>
static void zsweep_planes(benchmark::State& st) {
  using namespace ff;
  const int n = int(st.range(0));
  const grid_shape g = make_shape<T>(n);
  vec_field<T> u(g), conv(g), cz(g), y(g), x0(g);
  ffb::fill_random(u), ffb::fill_random(conv, 7);
  std::vector<aligned_vector<T>> acc(5, aligned_vector<T>(g.sz));
  const zsums<T> s{{acc[0].data(), acc[1].data(), acc[2].data(), acc[3].data(), acc[4].data()}};
  const adi_coeffs<T> cf{T(0.3), T(0.01)};
  const zlanes all{0, n, 0, Simd ? (n + simd::width<T> - 1) / simd::width<T> * simd::width<T> : n};
  auto zp = [&](int m) {
    return zplanes<T>{
        {u[0] + m * g.sz, u[1] + m * g.sz, u[2] + m * g.sz}, cz[0] + m * g.sz, cz[1] + m * g.sz};
  };
  T *yp[3] = {y[0], y[1], y[2]}, *xp[3] = {x0[0], x0[1], x0[2]}, *d0[3] = {u[0], u[1], u[2]};
  for (auto _ : st) {
    for (int m = 1; m < n; ++m)
      (Simd ? simd::zsweep_forward<T> : ref::zsweep_forward<T>)(cf, m, n, g, conv[2] + m * g.sz,
                                                                zp(m), zp(m - 1), s, all);
    (Simd ? simd::zsweep_x0<T> : ref::zsweep_x0<T>)(cf, n, g, conv[2], d0, zp(n - 1), s, all);
    for (int m = n - 1; m >= 1; --m)
      (Simd ? simd::zsweep_back<T>
            : ref::zsweep_back<T>)(m, n, g, zp(m), m + 1 < n ? cz[1] + (m + 1) * g.sz : nullptr, yp,
                                   xp, all);
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * n * n * n);
}
template <class T>
static void BM_ZsweepPlanes_Ref(benchmark::State& st) {
  zsweep_planes<T, false>(st);
}
template <class T>
static void BM_ZsweepPlanes_Simd(benchmark::State& st) {
  zsweep_planes<T, true>(st);
}
BENCHMARK_TEMPLATE(BM_ZsweepPlanes_Ref, double)->Arg(64)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_ZsweepPlanes_Simd, double)->Arg(64)->Arg(128)->Unit(benchmark::kMillisecond);

template <class T, bool Simd>
static void zsolve_planes(benchmark::State& st) {
  using namespace ff;
  const int n = int(st.range(0));
  spectrum<T> sp(n);
  for (auto& c : sp.c) c = std::complex<T>(T(0.3), T(-0.2));
  zsystem<T> zs(n, T(1) / n);
  const size_t N = size_t(n) * zs.ld;
  std::vector<aligned_vector<T>> tmi(zs.M, aligned_vector<T>(N)), tz = tmi;
  zsolve_tables(
      zs,
      [&](int e, const T* mi, const T* z) {
        std::copy(mi, mi + N, tmi[e].begin()), std::copy(z, z + N, tz[e].begin());
      },
      [&](int e, int which) -> const T* { return (which ? tz : tmi)[e].data(); });
  std::vector<zsolve_state<T>> stt = {zsolve_state<T>(zs), zsolve_state<T>(zs)};
  std::vector<aligned_vector<T>> x0(2, aligned_vector<T>(2 * size_t(n) * zs.nxc)), y = x0;
  for (auto _ : st) {
    for (int P = n - 1; P >= 0; --P) {
      const int m = P / 2, e = m == 0 ? 0 : zs.M - m;
      (Simd ? simd::zsolve_down<T> : ref::zsolve_down<T>)(zs, e, sp.reals(P),
                                                          e >= 2 ? sp.reals(P + 2) : nullptr,
                                                          stt[P % 2]);
    }
    for (int p = 0; p < 2; ++p)
      (Simd ? simd::zsolve_x0<T> : ref::zsolve_x0<T>)(zs, sp.reals(p), sp.reals(p + 2), stt[p],
                                                      x0[p].data());
    for (int P = 2; P < n; ++P) {
      const int e = zs.M - P / 2;
      (Simd ? simd::zsolve_up<T> : ref::zsolve_up<T>)(zs, e, sp.reals(P), y[P % 2].data(),
                                                      x0[P % 2].data(), tmi[e].data(),
                                                      tz[e].data());
    }
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * n * n * (n / 2 + 1));
}
template <class T>
static void BM_ZsolvePlanes_Ref(benchmark::State& st) {
  zsolve_planes<T, false>(st);
}
template <class T>
static void BM_ZsolvePlanes_Simd(benchmark::State& st) {
  zsolve_planes<T, true>(st);
}
BENCHMARK_TEMPLATE(BM_ZsolvePlanes_Ref, double)->Arg(64)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_ZsolvePlanes_Simd, double)->Arg(64)->Arg(128)->Unit(benchmark::kMillisecond);
