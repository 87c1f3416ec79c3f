// Interpolation (41) and spreading (42) of all torus points, and the spreading by plane owners on 1
// and 2 threads: items = fiber points.
#include <benchmark/benchmark.h>

#include <chrono>

#include "bench/bench_util.hpp"
#include "solver/output/summary.hpp"
#include "solver/step/scatter.hpp"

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

// The step's spreading by plane owners (solver/step/scatter.hpp) of the torus on 1 and then 2
// threads in every iteration, so that both see the same machine: the iteration time is the
// 2-thread one; the counters give the medians of both and their ratio, measured in one run.
template <class T, bool Simd>
static void owners_bench(benchmark::State& st) {
  const int n = int(st.range(0));
  ff::vec_field<T> F(ff::make_shape<T>(n));
  auto mk = ffb::torus_markers<T>(n);
  ff::marker_sort ms;
  ms.resize(mk.count, n, 1);
  for (int p = 0; p < mk.count; ++p) ms.key[p] = ms.cell_of(mk.y[p], mk.z[p], T(1) / n);
  ms.sort_serial();  // the markers are in this order already: the planes' bounds
  const T* f[3] = {mk.f[0].data(), mk.f[1].data(), mk.f[2].data()};
  std::vector<int> owners;
  auto spread_on = [&](int threads) {
    const auto t0 = std::chrono::steady_clock::now();
    ff::plane_owners(ms, threads, owners);
#pragma omp parallel num_threads(threads)
    {
      const int t = omp_get_thread_num();
      ff::spread_planes(Simd, ff::kernel_kind::cosine, mk.points(), f, ms, owners[t], owners[t + 1],
                        0, n, T(1) / n, T(1), ff::view(F));
    }
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  std::vector<double> t1, t2;
  for (auto _ : st) {
    t1.push_back(spread_on(1)), t2.push_back(spread_on(2));
    st.SetIterationTime(t2.back());
  }
  const double m1 = ff::median(t1), m2 = ff::median(t2);
  st.counters["ms_1thread"] = 1e3 * m1, st.counters["ms_2threads"] = 1e3 * m2;
  st.counters["speedup_2T"] = m1 / m2;
  st.SetItemsProcessed(st.iterations() * mk.count);
}
template <class T>
static void BM_OwnerSpread_Ref(benchmark::State& st) {
  owners_bench<T, false>(st);
}
template <class T>
static void BM_OwnerSpread_Simd(benchmark::State& st) {
  owners_bench<T, true>(st);
}
BENCHMARK_TEMPLATE(BM_OwnerSpread_Ref, double)
    ->Arg(64)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_OwnerSpread_Simd, double)->FF_PTS->UseManualTime();
