// A STREAM-like triad a = b + s c over arrays far larger than the caches: this machine's
// sustainable memory bandwidth, the yardstick of the memory-bound sweeps.
#include <benchmark/benchmark.h>

#include "kernels/simd.hpp"
#include "layout/aligned.hpp"

static void BM_Triad(benchmark::State& st) {
  const size_t n = size_t(st.range(0)) << 20;  // MiB of doubles per array
  ff::aligned_vector<double> a(n, 0.0), b(n, 1.0), c(n, 2.0);
  constexpr int W = ff::simd::width<double>;
  const ff::simd::vec<double> s(3.0);
  for (auto _ : st) {
    for (size_t i = 0; i < n; i += W)
      ff::simd::store_a(a.data() + i,
                        ff::simd::load_a(b.data() + i) + s * ff::simd::load_a(c.data() + i));
    benchmark::ClobberMemory();
  }
  st.SetBytesProcessed(st.iterations() * n * 3 * sizeof(double));  // STREAM counts 3 arrays
}
BENCHMARK(BM_Triad)->Arg(16)->Unit(benchmark::kMillisecond);
