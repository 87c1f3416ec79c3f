// Small measurements of a run: the vibration period, a state checksum, memory and timing.
#pragma once
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace ff {

// Period of a damped oscillation a(t): from the first extremum after t = 0 (the start-up is
// skipped), a least-squares fit of c0 + c1 t + e^{-g t}(A cos wt + B sin wt) over a grid of
// (w, g). Null when the best fit leaves more than 5% of the variance or lies at the search edge.
std::optional<double> estimate_period(const std::vector<double>& t, const std::vector<double>& a);

// FNV-1a 64-bit over raw bytes: the state checksum, bit-exact.
struct checksum {
  std::uint64_t h = 14695981039346656037ull;
  void add(const void* p, std::size_t bytes);
  std::string hex() const;
};

double peak_rss_mb();
// The bytes this process's heap holds now (allocated, not resident), kept in a running peak; and
// that peak: the largest of the notes so far (at the points a run notes them: its solvers made,
// a checkpoint read or written, each frame, the end).
std::size_t note_heap();
std::size_t heap_peak();
// fiberflow's version (CMake's project version): --version and every summary.json.
std::string version();
double median(std::vector<double> v);

}  // namespace ff
