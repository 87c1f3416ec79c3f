// Interpolation (41) and spreading (42) of all torus points: items = fiber points.
#include <benchmark/benchmark.h>

#include "bench/bench_util.hpp"

enum impl { ref_impl, simd_impl, paper_impl };

template <class T, impl I>
static void interp_bench(benchmark::State& st) {
  const int n = int(st.range(0));
  ff::vec_field<T> u(ff::make_shape<T>(n));
  ffb::fill_random(u);
  auto mk = ffb::torus_markers<T>(n);
  T* U[3] = {mk.u[0].data(), mk.u[1].data(), mk.u[2].data()};
  const auto uv = ff::view(std::as_const(u));
  const T h = T(1) / n;
  for (auto _ : st) {
    if (I == ref_impl) ff::ref::interp(ff::kernel_kind::cosine, uv, h, mk.points(), U);
    if (I == simd_impl) ff::simd::interp(ff::kernel_kind::cosine, uv, h, mk.points(), U);
    if (I == paper_impl) ff::simd::interp_gather(ff::kernel_kind::cosine, uv, h, mk.points(), U);
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * mk.count);
}
template <class T>
static void BM_Interp_Ref(benchmark::State& st) {
  interp_bench<T, ref_impl>(st);
}
template <class T>
static void BM_Interp_Simd(benchmark::State& st) {
  interp_bench<T, simd_impl>(st);
}
// The paper's DELTA/INDEX arrays and a vector GATHER per coefficient.
template <class T>
static void BM_Interp_SimdGather(benchmark::State& st) {
  interp_bench<T, paper_impl>(st);
}

template <class T, impl I>
static void spread_bench(benchmark::State& st) {
  const int n = int(st.range(0));
  ff::vec_field<T> F(ff::make_shape<T>(n));
  auto mk = ffb::torus_markers<T>(n);
  const T* f[3] = {mk.f[0].data(), mk.f[1].data(), mk.f[2].data()};
  const T h = T(1) / n;
  for (auto _ : st) {
    if (I == ref_impl)
      ff::ref::spread(ff::kernel_kind::cosine, mk.points(), f, h, T(1), ff::view(F));
    if (I == simd_impl)
      ff::simd::spread(ff::kernel_kind::cosine, mk.points(), f, h, T(1), ff::view(F));
    if (I == paper_impl)
      ff::simd::spread_scatter(ff::kernel_kind::cosine, mk.points(), f, h, T(1), ff::view(F));
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * mk.count);
}
template <class T>
static void BM_Spread_Ref(benchmark::State& st) {
  spread_bench<T, ref_impl>(st);
}
template <class T>
static void BM_Spread_Simd(benchmark::State& st) {
  spread_bench<T, simd_impl>(st);
}
// DELTA times force vectorized over the batch, then a point-by-point SCATTER.
template <class T>
static void BM_Spread_SimdScatter(benchmark::State& st) {
  spread_bench<T, paper_impl>(st);
}

#define FF_PTS Arg(64)->Arg(128)->Unit(benchmark::kMillisecond)
BENCHMARK_TEMPLATE(BM_Interp_Ref, double)->FF_PTS;
BENCHMARK_TEMPLATE(BM_Interp_Simd, double)->FF_PTS;
BENCHMARK_TEMPLATE(BM_Interp_SimdGather, double)->FF_PTS;
BENCHMARK_TEMPLATE(BM_Interp_Simd, float)->FF_PTS;
BENCHMARK_TEMPLATE(BM_Spread_Ref, double)->FF_PTS;
BENCHMARK_TEMPLATE(BM_Spread_Simd, double)->FF_PTS;
BENCHMARK_TEMPLATE(BM_Spread_SimdScatter, double)->FF_PTS;
BENCHMARK_TEMPLATE(BM_Spread_Simd, float)->FF_PTS;
