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

// The same triad on OpenMP threads (one parallel region per pass): what two cores draw from
// memory together, the ceiling of the memory-bound phases on 2 threads.
static void BM_TriadOmp(benchmark::State& st) {
  const size_t n = size_t(st.range(0)) << 20;
  const int threads = int(st.range(1));
  ff::aligned_vector<double> a(n, 0.0), b(n, 1.0), c(n, 2.0);
  constexpr int W = ff::simd::width<double>;
  const long blocks = long(n / W);
  for (auto _ : st) {
#pragma omp parallel for schedule(static) num_threads(threads)
    for (long i = 0; i < blocks; ++i)
      ff::simd::store_a(a.data() + i * W,
                        ff::simd::load_a(b.data() + i * W) +
                            ff::simd::vec<double>(3.0) * ff::simd::load_a(c.data() + i * W));
    benchmark::ClobberMemory();
  }
  st.SetBytesProcessed(st.iterations() * n * 3 * sizeof(double));
}
BENCHMARK(BM_TriadOmp)->Args({16, 1})->Args({16, 2})->Unit(benchmark::kMillisecond)->UseRealTime();
