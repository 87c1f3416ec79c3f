// Small measurements of a run: the vibration period, a state checksum, memory and timing.
#pragma once
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace ff {

// Period of a damped oscillation a(t) that starts at rest (t = 0 is an extremum): twice the mean
// spacing of its extrema, after wiggles smaller than a tenth of the range are dropped in pairs.
// Null when no swing follows t = 0.
std::optional<double> estimate_period(const std::vector<double>& t, const std::vector<double>& a);

// FNV-1a 64-bit over raw bytes: the state checksum, bit-exact.
struct checksum {
  std::uint64_t h = 1469598103934665603ull;
  void add(const void* p, std::size_t bytes);
  std::string hex() const;
};

double peak_rss_mb();
double median(std::vector<double> v);

}  // namespace ff
