// Interpolation (41) and spreading (42) of all torus points: items = fiber points.
#include <benchmark/benchmark.h>

#include "bench/bench_util.hpp"

template <class T>
static void BM_Interp_Ref(benchmark::State& st) {
  const int n = int(st.range(0));
  ff::vec_field<T> u(ff::make_shape<T>(n));
  ffb::fill_random(u);
  auto mk = ffb::torus_markers<T>(n);
  T* U[3] = {mk.u[0].data(), mk.u[1].data(), mk.u[2].data()};
  for (auto _ : st) {
    ff::ref::interp(ff::kernel_kind::cosine, ff::view(std::as_const(u)), T(1) / n, mk.points(), U);
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * mk.count);
}
BENCHMARK_TEMPLATE(BM_Interp_Ref, double)->Arg(32)->Arg(64)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_Interp_Ref, float)->Arg(64)->Unit(benchmark::kMillisecond);

template <class T>
static void BM_Spread_Ref(benchmark::State& st) {
  const int n = int(st.range(0));
  ff::vec_field<T> F(ff::make_shape<T>(n));
  auto mk = ffb::torus_markers<T>(n);
  const T* f[3] = {mk.f[0].data(), mk.f[1].data(), mk.f[2].data()};
  for (auto _ : st) {
    ff::ref::spread(ff::kernel_kind::cosine, mk.points(), f, T(1) / n, T(1), ff::view(F));
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * mk.count);
}
BENCHMARK_TEMPLATE(BM_Spread_Ref, double)->Arg(32)->Arg(64)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_Spread_Ref, float)->Arg(64)->Unit(benchmark::kMillisecond);
