// An open fiber's bending force (kernels/bending.hpp) on the torus's outer layer, taken as open
// fibers (Newton with it: BM_NewtonBending_* in bench_fibers.cpp).
#include <benchmark/benchmark.h>

#include "bench/bench_util.hpp"

template <class T, bool Simd>
static void bending_bench(benchmark::State& st) {
  ffb::layer<T> L(ffb::torus(int(st.range(0)))[0]);
  const T kappa = T(1e-3);
  for (auto _ : st) {
    if (Simd)
      ff::simd::bending_force(kappa, L.ds, L.X.cview(), L.f.view());
    else
      ff::ref::bending_force(kappa, L.ds, L.X.cview(), L.f.view());
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * L.X.nf * L.X.np);
}
template <class T>
static void BM_Bending_Ref(benchmark::State& st) {
  bending_bench<T, false>(st);
}
template <class T>
static void BM_Bending_Simd(benchmark::State& st) {
  bending_bench<T, true>(st);
}
BENCHMARK_TEMPLATE(BM_Bending_Ref, double)->Arg(64)->Arg(128)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Bending_Simd, double)->Arg(64)->Arg(128)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Bending_Simd, float)->Arg(64)->Unit(benchmark::kMicrosecond);
