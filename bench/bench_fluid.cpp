// The fluid kernels on an N^3 lattice: ADI sweeps (50), divergence, Poisson (53), full step.
#include <benchmark/benchmark.h>

#include "bench/bench_util.hpp"

template <class T>
static void BM_Adi_Ref(benchmark::State& st) {
  const int n = int(st.range(0)), axis = int(st.range(1));
  ff::vec_field<T> u(ff::make_shape<T>(n)), un(ff::make_shape<T>(n));
  ffb::fill_random(u), ffb::fill_random(un, 7);
  std::vector<T> scratch(7 * n);
  const ff::adi_coeffs<T> cf{T(0.3), T(0.01)};
  for (auto _ : st) {
    ff::ref::adi_sweep(axis, cf, un[axis], ff::view(u), scratch.data());
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * n * n * n);
}
BENCHMARK_TEMPLATE(BM_Adi_Ref, double)
    ->ArgsProduct({{32, 64}, {0, 1, 2}})
    ->ArgNames({"n", "axis"})
    ->Unit(benchmark::kMillisecond);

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
