// Delta coefficients (39)-(40) of the torus points, in batches of 64: items = fiber points.
#include <benchmark/benchmark.h>

#include "bench/bench_util.hpp"

template <class T>
static void BM_Delta_Ref(benchmark::State& st) {
  const int n = int(st.range(0));
  auto mk = ffb::torus_markers<T>(n);
  ff::ref::stencil<T> s;
  for (auto _ : st)
    for (int p = 0; p < mk.count; ++p) {
      ff::ref::point_stencil(ff::kernel_kind::cosine, mk.x[p], mk.y[p], mk.z[p], T(1) / n, n, s);
      benchmark::DoNotOptimize(s);
    }
  st.SetItemsProcessed(st.iterations() * mk.count);
}
template <class T>
static void BM_Delta_Simd(benchmark::State& st) {
  const int n = int(st.range(0));
  auto mk = ffb::torus_markers<T>(n);
  ff::simd::delta_batch<T> d;
  const auto g = ff::make_shape<T>(n);
  for (auto _ : st)
    for (int first = 0; first < mk.count; first += ff::batch_size) {
      ff::simd::delta_coefficients(ff::kernel_kind::cosine, mk.points(), first, T(1) / n, g, d);
      benchmark::DoNotOptimize(d);
    }
  st.SetItemsProcessed(st.iterations() * mk.count);
}
BENCHMARK_TEMPLATE(BM_Delta_Ref, double)->Arg(64)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Delta_Simd, double)->Arg(64)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Delta_Simd, float)->Arg(64)->Unit(benchmark::kMicrosecond);
