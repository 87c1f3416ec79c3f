// The fluid kernels on an N^3 lattice: ADI sweeps (50), divergence, Poisson (53), full step.
#include <benchmark/benchmark.h>

#include "bench/bench_util.hpp"

// One sweep along `axis` of an N^3 lattice; bytes = conv read + 3 components read and written.
template <class T, bool Simd>
static void adi_bench(benchmark::State& st, bool padded) {
  const int n = int(st.range(0)), axis = int(st.range(1));
  ff::vec_field<T> u(ff::make_shape<T>(n, padded)), un(ff::make_shape<T>(n, padded));
  ffb::fill_random(u), ffb::fill_random(un, 7);
  std::vector<T, ff::aligned_allocator<T>> scratch(ff::adi_scratch_size<T>(n));
  const ff::adi_coeffs<T> cf{T(0.3), T(0.01)};
  for (auto _ : st) {
    if (Simd) ff::simd::adi_sweep(axis, cf, un[axis], ff::view(u), scratch.data());
    else ff::ref::adi_sweep(axis, cf, un[axis], ff::view(u), scratch.data());
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * n * n * n);
  st.SetBytesProcessed(st.iterations() * n * n * n * 7 * sizeof(T));
}
template <class T>
static void BM_Adi_Ref(benchmark::State& st) { adi_bench<T, false>(st, true); }
template <class T>
static void BM_Adi_Simd(benchmark::State& st) { adi_bench<T, true>(st, true); }
// The paper's odd-stride point on today's caches: the same sweep with power-of-two strides.
template <class T>
static void BM_Adi_SimdUnpadded(benchmark::State& st) { adi_bench<T, true>(st, false); }
#define FF_ADI_ARGS ArgsProduct({{64, 128}, {0, 1, 2}})->ArgNames({"n", "axis"})->Unit(benchmark::kMillisecond)
BENCHMARK_TEMPLATE(BM_Adi_Ref, double)->FF_ADI_ARGS;
BENCHMARK_TEMPLATE(BM_Adi_Simd, double)->FF_ADI_ARGS;
BENCHMARK_TEMPLATE(BM_Adi_SimdUnpadded, double)->FF_ADI_ARGS;
BENCHMARK_TEMPLATE(BM_Adi_Simd, float)->FF_ADI_ARGS;

template <class T>
static void BM_Divergence_Ref(benchmark::State& st) {
  const int n = int(st.range(0));
  ff::vec_field<T> u(ff::make_shape<T>(n));
  ff::scalar_field<T> d(u.g);
  ffb::fill_random(u);
  for (auto _ : st) {
    ff::ref::divergence(ff::view(std::as_const(u)), T(1) / n, T(1), d.data());
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * n * n * n);
}
BENCHMARK_TEMPLATE(BM_Divergence_Ref, double)->Arg(64)->Unit(benchmark::kMillisecond);

template <class T>
static void BM_Poisson_Ref(benchmark::State& st) {
  const int n = int(st.range(0));
  const auto g = ff::make_shape<T>(n);
  ff::scalar_field<T> rhs(g), p(g);
  ff::fourier_toeplitz<T> ft(g, T(1) / n);
  for (auto& v : rhs.v) v = T(0.5);
  for (auto _ : st) {
    ft.solve(rhs.data(), p.data());
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * n * n * n);
}
BENCHMARK_TEMPLATE(BM_Poisson_Ref, double)->Arg(32)->Arg(64)->Unit(benchmark::kMillisecond);

// One whole step of the torus (44)-(54).
template <class T>
static void BM_Step_Ref(benchmark::State& st) {
  const int n = int(st.range(0));
  ff::step_config cfg;
  cfg.n = n, cfg.dt = ff::scene::paper_dt(n), cfg.beta = cfg.dt;
  ff::ib_solver<T> s(cfg, ffb::torus(n));
  for (auto _ : st) benchmark::DoNotOptimize(s.step());
}
BENCHMARK_TEMPLATE(BM_Step_Ref, double)->Arg(32)->Arg(64)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_Step_Ref, float)->Arg(64)->Unit(benchmark::kMillisecond);
