// The implicit coupling's fiber kernels on the torus's outer layer: K z (67), (75)-(78) once per
// Krylov product, and the optional preconditioner (I - lam K)^-1 (76)-(79) with the implicit
// coupling's beta = 1 (lanes = fibers in the SIMD versions).
#include <benchmark/benchmark.h>

#include <cmath>

#include "bench/bench_util.hpp"
#include "kernels/fiber_jacobian.hpp"

template <class T>
struct jacobian_case {
  ffb::layer<T> L;
  ff::fiber_block<T> z, out;
  ff::newton_params<T> prm;
  explicit jacobian_case(int n) : L(ffb::torus(n)[0]), z(L.X.nf, L.X.np), out(L.X.nf, L.X.np) {
    for (size_t q = 0; q < z.x.size(); ++q)  // a displacement of a tenth of h
      z.x[q] = T(0.1 / n * std::sin(double(q))), z.y[q] = T(0.1 / n * std::cos(double(q))),
      z.z[q] = T(0.05 / n);
    const auto g = ffb::torus(n)[0];
    const double h = 1.0 / n, dt = 4 * ff::scene::paper_dt(n), c = 3 / (8 * h);
    prm.lam = T(dt * dt * g.dq * g.ds * c * c * c);
  }
};

template <class T, bool Simd>
static void jacobian_bench(benchmark::State& st) {
  jacobian_case<T> b(int(st.range(0)));
  const auto& L = b.L;
  for (auto _ : st) {
    if (Simd)
      for (int l = 0; l < L.X.ld; l += ff::simd::width<T>)
        ff::simd::fiber_jacobian(L.law, L.ds, b.prm, L.X.cview(), b.z.cview(), b.out.view(), l);
    else
      for (int l = 0; l < L.X.nf; ++l)
        ff::ref::fiber_jacobian(L.law, L.ds, b.prm, L.X.cview(), b.z.cview(), b.out.view(), l);
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * L.X.nf * L.X.np);
}
template <class T>
static void BM_FiberJacobian_Ref(benchmark::State& st) {
  jacobian_bench<T, false>(st);
}
template <class T>
static void BM_FiberJacobian_Simd(benchmark::State& st) {
  jacobian_bench<T, true>(st);
}
BENCHMARK_TEMPLATE(BM_FiberJacobian_Ref, double)->Arg(64)->Arg(128)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_FiberJacobian_Simd, double)->Arg(64)->Arg(128)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_FiberJacobian_Simd, float)->Arg(64)->Unit(benchmark::kMicrosecond);

template <class T, bool Simd>
static void precondition_bench(benchmark::State& st) {
  jacobian_case<T> b(int(st.range(0)));
  const auto& L = b.L;
  ff::ref::newton_work<T> wr;
  ff::simd::newton_work<T> ws;
  wr.resize(L.X.np), ws.resize(L.X.np);
  for (auto _ : st) {
    if (Simd)
      for (int l = 0; l < L.X.ld; l += ff::simd::width<T>)
        ff::simd::coupling_precondition(L.law, L.ds, b.prm, L.X.cview(), b.z.cview(), b.out.view(),
                                        l, ws);
    else
      for (int l = 0; l < L.X.nf; ++l)
        ff::ref::coupling_precondition(L.law, L.ds, b.prm, L.X.cview(), b.z.cview(), b.out.view(),
                                       l, wr);
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * L.X.nf * L.X.np);
}
template <class T>
static void BM_CouplingPrecondition_Ref(benchmark::State& st) {
  precondition_bench<T, false>(st);
}
template <class T>
static void BM_CouplingPrecondition_Simd(benchmark::State& st) {
  precondition_bench<T, true>(st);
}
BENCHMARK_TEMPLATE(BM_CouplingPrecondition_Ref, double)->Arg(64)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_CouplingPrecondition_Simd, double)->Arg(64)->Unit(benchmark::kMicrosecond);
