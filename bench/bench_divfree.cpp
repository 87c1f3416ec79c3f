// The divergence-free pair (kernels/divfree.hpp) on all torus points, beside the paper's
// interpolation and spreading in bench_interaction.cpp (items = fiber points), and the spectral
// vector potential (kernels/vector_potential.hpp) of a whole lattice (items = nodes).
#include <benchmark/benchmark.h>

#include "bench/bench_util.hpp"
#include "kernels/divfree.hpp"
#include "kernels/vector_potential.hpp"

template <class T, bool Simd>
static void curl_interp_bench(benchmark::State& st) {
  const int n = int(st.range(0));
  ff::vec_field<T> A(ff::make_shape<T>(n));
  ffb::fill_random(A);
  auto mk = ffb::torus_markers<T>(n);
  T* U[3] = {mk.u[0].data(), mk.u[1].data(), mk.u[2].data()};
  const auto av = ff::view(std::as_const(A));
  const T h = T(1) / n;
  for (auto _ : st) {
    if (Simd)
      ff::simd::curl_interp(av, h, mk.points(), U);
    else
      ff::ref::curl_interp(av, h, mk.points(), U);
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * mk.count);
}
template <class T>
static void BM_CurlInterp_Ref(benchmark::State& st) {
  curl_interp_bench<T, false>(st);
}
template <class T>
static void BM_CurlInterp_Simd(benchmark::State& st) {
  curl_interp_bench<T, true>(st);
}

template <class T, bool Simd>
static void curl_spread_bench(benchmark::State& st) {
  const int n = int(st.range(0));
  ff::vec_field<T> F(ff::make_shape<T>(n));
  auto mk = ffb::torus_markers<T>(n);
  const T* f[3] = {mk.f[0].data(), mk.f[1].data(), mk.f[2].data()};
  const T h = T(1) / n;
  for (auto _ : st) {
    if (Simd)
      ff::simd::curl_spread(mk.points(), f, h, T(1), ff::view(F));
    else
      ff::ref::curl_spread(mk.points(), f, h, T(1), ff::view(F));
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * mk.count);
}
template <class T>
static void BM_CurlSpread_Ref(benchmark::State& st) {
  curl_spread_bench<T, false>(st);
}
template <class T>
static void BM_CurlSpread_Simd(benchmark::State& st) {
  curl_spread_bench<T, true>(st);
}

// A = M u on one thread: three 2D r2c per plane, the z-columns and the symbol, three 2D c2r.
template <class T, bool Simd>
static void potential_bench(benchmark::State& st) {
  const int n = int(st.range(0));
  ff::vec_field<T> u(ff::make_shape<T>(n)), A(u.g);
  ffb::fill_random(u);
  ff::vector_potential<T> M(u.g, Simd);
  for (auto _ : st) {
    M.forward(ff::view(std::as_const(u)), 0, n);
    M.columns(0, n);
    M.inverse(ff::view(A), 0, n);
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * n * n * n);
}
template <class T>
static void BM_VectorPotential_Ref(benchmark::State& st) {
  potential_bench<T, false>(st);
}
template <class T>
static void BM_VectorPotential_Simd(benchmark::State& st) {
  potential_bench<T, true>(st);
}

#define FF_PTS Arg(64)->Arg(128)->Unit(benchmark::kMillisecond)
BENCHMARK_TEMPLATE(BM_CurlInterp_Ref, double)->FF_PTS;
BENCHMARK_TEMPLATE(BM_CurlInterp_Simd, double)->FF_PTS;
BENCHMARK_TEMPLATE(BM_CurlInterp_Simd, float)->FF_PTS;
BENCHMARK_TEMPLATE(BM_CurlSpread_Ref, double)->FF_PTS;
BENCHMARK_TEMPLATE(BM_CurlSpread_Simd, double)->FF_PTS;
BENCHMARK_TEMPLATE(BM_CurlSpread_Simd, float)->FF_PTS;
BENCHMARK_TEMPLATE(BM_VectorPotential_Ref, double)->FF_PTS;
BENCHMARK_TEMPLATE(BM_VectorPotential_Simd, double)->FF_PTS;
