// Fiber forces (34)-(38) and the implicit forces by Newton (44)-(47) on the torus layers.
#include <benchmark/benchmark.h>

#include <cmath>

#include "bench/bench_util.hpp"

template <class T, bool Simd>
static void force_bench(benchmark::State& st) {
  ffb::layer<T> L(ffb::torus(int(st.range(0)))[0]);
  for (auto _ : st) {
    if (Simd)
      ff::simd::fiber_force(L.law, L.ds, L.X.cview(), L.f.view());
    else
      ff::ref::fiber_force(L.law, L.ds, L.X.cview(), L.f.view());
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * L.X.nf * L.X.np);
}
template <class T>
static void BM_FiberForce_Ref(benchmark::State& st) {
  force_bench<T, false>(st);
}
template <class T>
static void BM_FiberForce_Simd(benchmark::State& st) {
  force_bench<T, true>(st);
}
BENCHMARK_TEMPLATE(BM_FiberForce_Ref, double)->Arg(64)->Arg(128)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_FiberForce_Simd, double)->Arg(64)->Arg(128)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_FiberForce_Simd, float)->Arg(64)->Unit(benchmark::kMicrosecond);

// Newton (44)-(47) on the outer layer from a predictor 0.1 h off the fibers' configuration, with
// beta = 1 (a stiff implicit system: several iterations), lanes = fibers in the SIMD version.
// Tethered: the same fibers cut open (the non-periodic block solve), every point tethered to
// where it was (kappa 1e4, the Jacobian's diagonal term), and an active tension a k_a t^2.
// Bending: tethered, and stiff in bending on the scale of a step (lam kappa_b / ds^4 = 10,
// bending.hpp), which makes each solve block-pentadiagonal.
template <class T, bool Simd, bool Tethered = false, bool Bending = false>
static void newton_bench(benchmark::State& st) {
  const int n = int(st.range(0));
  const auto g = ffb::torus(n)[0];
  ffb::layer<T> L(g);
  const ff::fiber_block<T> Y = L.X;
  ff::aligned_vector<T> kappa(L.X.x.size(), T(1e4));
  for (size_t q = 0; q < L.X.x.size(); ++q) L.X.x[q] += T(0.1 / n * std::sin(double(q)));
  ff::ref::newton_work<T> wr;
  ff::simd::newton_work<T> ws;
  wr.resize(g.np), ws.resize(g.np);
  const double h = 1.0 / n, dt = ff::scene::paper_dt(n), c = 3 / (8 * h);
  ff::newton_params<T> prm{T(dt * dt * g.dq * g.ds * c * c * c),
                           T((sizeof(T) == 8 ? 1e-10 : 1e-4) * h), 30};
  if (Tethered) {
    prm.open = true, prm.kappa = kappa.data(), prm.anchor = Y.cview();
    L.law.ka = T(0.5 * g.law.k);
  }
  if (Bending) prm.bending = T(10 * std::pow(g.ds, 4) / double(prm.lam));
  int its = 0;
  for (auto _ : st)
    its = Simd ? ff::simd::implicit_force(L.law, L.ds, prm, L.X.cview(), L.f.view(), ws)
               : ff::ref::implicit_force(L.law, L.ds, prm, L.X.cview(), L.f.view(), wr);
  st.counters["iterations"] = its;
  st.SetItemsProcessed(st.iterations() * L.X.nf * L.X.np);
}
template <class T>
static void BM_Newton_Ref(benchmark::State& st) {
  newton_bench<T, false>(st);
}
template <class T>
static void BM_Newton_Simd(benchmark::State& st) {
  newton_bench<T, true>(st);
}
BENCHMARK_TEMPLATE(BM_Newton_Ref, double)->Arg(64)->Arg(128)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_Newton_Simd, double)->Arg(64)->Arg(128)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_Newton_Simd, float)->Arg(64)->Unit(benchmark::kMillisecond);

template <class T>
static void BM_NewtonTethered_Ref(benchmark::State& st) {
  newton_bench<T, false, true>(st);
}
template <class T>
static void BM_NewtonTethered_Simd(benchmark::State& st) {
  newton_bench<T, true, true>(st);
}
BENCHMARK_TEMPLATE(BM_NewtonTethered_Ref, double)->Arg(64)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_NewtonTethered_Simd, double)->Arg(64)->Unit(benchmark::kMillisecond);

template <class T>
static void BM_NewtonBending_Ref(benchmark::State& st) {
  newton_bench<T, false, true, true>(st);
}
template <class T>
static void BM_NewtonBending_Simd(benchmark::State& st) {
  newton_bench<T, true, true, true>(st);
}
BENCHMARK_TEMPLATE(BM_NewtonBending_Ref, double)->Arg(64)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_NewtonBending_Simd, double)->Arg(64)->Unit(benchmark::kMillisecond);
