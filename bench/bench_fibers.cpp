// Fiber forces (34)-(38) and the implicit forces by Newton (44)-(47) on the torus layers.
#include <benchmark/benchmark.h>

#include "bench/bench_util.hpp"

template <class T>
struct layer {
  ff::fiber_block<T> X, f;
  ff::tension_law<T> law;
  T ds;
  explicit layer(const ff::group_init& g)
      : X(g.nf, g.np), f(g.nf, g.np), law{g.law.kind, T(g.law.k), T(g.law.t0)}, ds(T(g.ds)) {
    for (int k = 0; k < g.np; ++k)
      for (int l = 0; l < g.nf; ++l) {
        const size_t s = size_t(k) * g.nf + l;
        const auto d = X.view().at(k, l);
        X.x[d] = T(g.x[s]), X.y[d] = T(g.y[s]), X.z[d] = T(g.z[s]);
      }
    X.fill_padding();
  }
};

template <class T>
static void BM_FiberForce_Ref(benchmark::State& st) {
  layer<T> L(ffb::torus(int(st.range(0)))[0]);
  for (auto _ : st) {
    ff::ref::fiber_force(L.law, L.ds, L.X.cview(), L.f.view());
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * L.X.nf * L.X.np);
}
BENCHMARK_TEMPLATE(BM_FiberForce_Ref, double)->Arg(64)->Unit(benchmark::kMicrosecond);

// Newton from a predictor displaced off the fibers' configuration, the paper's beta = dt.
template <class T>
static void BM_Newton_Ref(benchmark::State& st) {
  const int n = int(st.range(0));
  const auto g = ffb::torus(n)[0];
  layer<T> L(g);
  ff::ref::newton_work<T> w;
  w.resize(g.np);
  const double h = 1.0 / n, dt = ff::scene::paper_dt(n), c = 3 / (8 * h);
  const ff::newton_params<T> prm{T(dt * dt * dt * g.dq * g.ds * c * c * c), T(1e-10 * h), 30};
  int its = 0;
  for (auto _ : st) its = ff::ref::implicit_force(L.law, L.ds, prm, L.X.cview(), L.f.view(), w);
  st.counters["iterations"] = its;
  st.SetItemsProcessed(st.iterations() * L.X.nf * L.X.np);
}
BENCHMARK_TEMPLATE(BM_Newton_Ref, double)->Arg(64)->Unit(benchmark::kMillisecond);
