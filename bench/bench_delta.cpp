#include <benchmark/benchmark.h>
#include "kernels/delta.hpp"
static void BM_Delta_Ref(benchmark::State& st) {
  double w[4], s = 0.3;
  for (auto _ : st) { benchmark::DoNotOptimize(ff::ref::axis_weights(ff::kernel_kind::cosine, s, w)); s += 1e-9; }
}
BENCHMARK(BM_Delta_Ref);
