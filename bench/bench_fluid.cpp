// The fluid kernels on an N^3 lattice: ADI sweeps (50), divergence, Poisson (53), full step.
#include <benchmark/benchmark.h>

#include "bench/bench_util.hpp"
#include "solver/step/markers.hpp"

// One sweep along `axis` of an N^3 lattice; bytes = conv read + 3 components read and written.
template <class T, bool Simd>
static void adi_bench(benchmark::State& st, bool padded) {
  const int n = int(st.range(0)), axis = int(st.range(1));
  ff::vec_field<T> u(ff::make_shape<T>(n, padded)), un(ff::make_shape<T>(n, padded));
  ffb::fill_random(u), ffb::fill_random(un, 7);
  std::vector<T, ff::aligned_allocator<T>> scratch(ff::adi_scratch_size<T>(n));
  const ff::adi_coeffs<T> cf{T(0.3), T(0.01)};
  for (auto _ : st) {
    if (Simd)
      ff::simd::adi_sweep(axis, cf, un[axis], ff::view(u), scratch.data());
    else
      ff::ref::adi_sweep(axis, cf, un[axis], ff::view(u), scratch.data());
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * n * n * n);
  st.SetBytesProcessed(st.iterations() * n * n * n * 7 * sizeof(T));
}
template <class T>
static void BM_Adi_Ref(benchmark::State& st) {
  adi_bench<T, false>(st, true);
}
template <class T>
static void BM_Adi_Simd(benchmark::State& st) {
  adi_bench<T, true>(st, true);
}
// The paper's odd-stride point on today's caches: the same sweep with power-of-two strides.
template <class T>
static void BM_Adi_SimdUnpadded(benchmark::State& st) {
  adi_bench<T, true>(st, false);
}
#define FF_ADI_ARGS \
  ArgsProduct({{64, 128}, {0, 1, 2}})->ArgNames({"n", "axis"})->Unit(benchmark::kMillisecond)
BENCHMARK_TEMPLATE(BM_Adi_Ref, double)->FF_ADI_ARGS;
BENCHMARK_TEMPLATE(BM_Adi_Simd, double)->FF_ADI_ARGS;
BENCHMARK_TEMPLATE(BM_Adi_SimdUnpadded, double)->FF_ADI_ARGS;
BENCHMARK_TEMPLATE(BM_Adi_Simd, float)->FF_ADI_ARGS;

// Divergence and gradient correction (51)-(52): bytes = the arrays read and written.
template <class T, bool Simd>
static void stencil_bench(benchmark::State& st) {
  const int n = int(st.range(0));
  ff::vec_field<T> u(ff::make_shape<T>(n));
  ff::scalar_field<T> d(u.g);
  ffb::fill_random(u);
  for (auto _ : st) {
    if (Simd)
      ff::simd::divergence(ff::view(std::as_const(u)), T(1) / n, T(1), d.data());
    else
      ff::ref::divergence(ff::view(std::as_const(u)), T(1) / n, T(1), d.data());
    if (Simd)
      ff::simd::grad_correct(d.data(), T(1) / n, T(1e-9), ff::view(u));
    else
      ff::ref::grad_correct(d.data(), T(1) / n, T(1e-9), ff::view(u));
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * n * n * n);
  st.SetBytesProcessed(st.iterations() * n * n * n * 8 * sizeof(T));
}
template <class T>
static void BM_Stencil_Ref(benchmark::State& st) {
  stencil_bench<T, false>(st);
}
template <class T>
static void BM_Stencil_Simd(benchmark::State& st) {
  stencil_bench<T, true>(st);
}
BENCHMARK_TEMPLATE(BM_Stencil_Ref, double)->Arg(64)->Arg(128)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_Stencil_Simd, double)->Arg(64)->Arg(128)->Unit(benchmark::kMillisecond);

// The Fourier-Toeplitz z-solves alone (53), on the spectrum of a random right-hand side.
template <class T, bool Simd>
static void zsolve_bench(benchmark::State& st) {
  const int n = int(st.range(0));
  const auto g = ff::make_shape<T>(n);
  ff::spectrum<T> sp(n);
  for (auto& c : sp.c) c = std::complex<T>(T(0.3), T(-0.2));
  ff::aligned_vector<T> scratch(ff::simd::zsolve_scratch_size<T>(n));
  const ff::zsystem<T> zs(n, T(1) / n);
  for (auto _ : st) {
    if (Simd)
      ff::simd::zsolve(sp, zs, scratch.data());
    else
      ff::ref::zsolve(sp, zs, scratch.data());
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * n * n * (n / 2 + 1));
  // the spectrum read and written once, the factors (3 tables of a mode each) read once
  st.SetBytesProcessed(st.iterations() * n * n * (n / 2 + 1) * (2 * 2 + 3 * 0.5) * sizeof(T));
  (void)g;
}
template <class T>
static void BM_Zsolve_Ref(benchmark::State& st) {
  zsolve_bench<T, false>(st);
}
template <class T>
static void BM_Zsolve_Simd(benchmark::State& st) {
  zsolve_bench<T, true>(st);
}
BENCHMARK_TEMPLATE(BM_Zsolve_Ref, double)->Arg(64)->Arg(128)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_Zsolve_Simd, double)->Arg(64)->Arg(128)->Unit(benchmark::kMillisecond);

// The whole Poisson solve (2D FFTs of every plane + z-solves), and one FFTW 3D r2c + c2r of the
// same lattice: the yardstick of the step.
template <class T, bool Simd>
static void poisson_bench(benchmark::State& st) {
  const int n = int(st.range(0));
  const auto g = ff::make_shape<T>(n);
  ff::scalar_field<T> rhs(g), p(g);
  ff::fourier_toeplitz<T> ft(g, T(1) / n, Simd);
  for (auto& v : rhs.v) v = T(0.5);
  for (auto _ : st) {
    ft.solve(rhs.data(), p.data());
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * n * n * n);
}
template <class T>
static void BM_Poisson_Ref(benchmark::State& st) {
  poisson_bench<T, false>(st);
}
template <class T>
static void BM_Poisson_Simd(benchmark::State& st) {
  poisson_bench<T, true>(st);
}
BENCHMARK_TEMPLATE(BM_Poisson_Ref, double)->Arg(64)->Arg(128)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_Poisson_Simd, double)->Arg(64)->Arg(128)->Unit(benchmark::kMillisecond);

static void BM_Fft3d(benchmark::State& st) {
  const int n = int(st.range(0));
  ff::aligned_vector<double> r(size_t(n) * n * n);
  ff::aligned_vector<std::complex<double>> c(size_t(n) * n * (n / 2 + 1));
  auto* cc = reinterpret_cast<fftw_complex*>(c.data());
  fftw_plan f = fftw_plan_dft_r2c_3d(n, n, n, r.data(), cc, FFTW_MEASURE);
  fftw_plan b = fftw_plan_dft_c2r_3d(n, n, n, cc, r.data(), FFTW_MEASURE);
  for (auto& v : r) v = 0.5;
  for (auto _ : st) {
    fftw_execute(f), fftw_execute(b);
    benchmark::ClobberMemory();
  }
  fftw_destroy_plan(f), fftw_destroy_plan(b);
  st.SetItemsProcessed(st.iterations() * n * n * n);
}
BENCHMARK(BM_Fft3d)->Arg(64)->Arg(128)->Unit(benchmark::kMillisecond);

// The plane transforms of the Poisson solve on 2 threads, two ways: the solver's (one plane
// plan, planes shared out by OpenMP, new-array execute), and one FFTW plan over all n planes
// on FFTW's own 2 threads (FFTW_MEASURE). Forward and inverse.
static void BM_PlaneFft_OmpPlanes(benchmark::State& st) {
  const int n = int(st.range(0)), nt = int(st.range(1));
  const auto g = ff::make_shape<double>(n);
  ff::scalar_field<double> rhs(g), p(g);
  ff::fourier_toeplitz<double> ft(g, 1.0 / n, true, nt);
  for (auto& v : rhs.v) v = 0.5;
  for (auto _ : st) {
#pragma omp parallel num_threads(nt)
    {
      const auto [k0, k1] = ff::share(n, omp_get_thread_num(), nt);
      ft.forward(rhs.data(), k0, k1);
#pragma omp barrier
      ft.inverse(p.data(), k0, k1);
    }
    benchmark::ClobberMemory();
  }
}
static void BM_PlaneFft_FftwThreads(benchmark::State& st) {
  const int n = int(st.range(0)), nt = int(st.range(1));
  const auto g = ff::make_shape<double>(n);
  ff::scalar_field<double> rhs(g), p(g);
  ff::spectrum<double> sp(n);
  ff::fftw_api<double>::init_threads();
  int dims[2] = {n, n}, rem[2] = {n, int(g.sy)}, cem[2] = {n, n / 2 + 1};
  auto* cc = reinterpret_cast<fftw_complex*>(sp.plane(0));
  fftw_plan f, b;
  {
    std::lock_guard<std::mutex> lock(ff::fftw_planner_mutex());
    fftw_plan_with_nthreads(nt);
    f = fftw_plan_many_dft_r2c(2, dims, n, rhs.data(), rem, 1, int(g.sz), cc, cem, 1,
                               int(sp.cplane), FFTW_MEASURE);
    b = fftw_plan_many_dft_c2r(2, dims, n, cc, cem, 1, int(sp.cplane), p.data(), rem, 1, int(g.sz),
                               FFTW_MEASURE);
    fftw_plan_with_nthreads(1);
  }
  for (auto& v : rhs.v) v = 0.5;
  for (auto _ : st) {
    fftw_execute(f), fftw_execute(b);
    benchmark::ClobberMemory();
  }
  std::lock_guard<std::mutex> lock(ff::fftw_planner_mutex());
  fftw_destroy_plan(f), fftw_destroy_plan(b);
  ff::restore_shipped_wisdom<double>();
}
BENCHMARK(BM_PlaneFft_OmpPlanes)
    ->ArgsProduct({{64, 128}, {1, 2}})
    ->ArgNames({"n", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_PlaneFft_FftwThreads)
    ->ArgsProduct({{64, 128}, {1, 2}})
    ->ArgNames({"n", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// One whole step of the torus (44)-(54).
template <class T, bool Simd>
static void step_bench(benchmark::State& st) {
  const int n = int(st.range(0));
  ff::step_config cfg;
  cfg.n = n, cfg.dt = ff::scene::paper_dt(n), cfg.beta = cfg.dt, cfg.simd = Simd;
  ff::ib_solver<T> s(cfg, ffb::torus(n));
  for (auto _ : st) benchmark::DoNotOptimize(s.step());
}
template <class T>
static void BM_Step_Ref(benchmark::State& st) {
  step_bench<T, false>(st);
}
template <class T>
static void BM_Step_Simd(benchmark::State& st) {
  step_bench<T, true>(st);
}
BENCHMARK_TEMPLATE(BM_Step_Ref, double)->Arg(64)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_Step_Simd, double)->Arg(64)->Arg(128)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_Step_Simd, float)->Arg(64)->Arg(128)->Unit(benchmark::kMillisecond);
