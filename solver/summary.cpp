#include "solver/summary.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <cstdio>

namespace ff {

std::optional<double> estimate_period(const std::vector<double>& t, const std::vector<double>& a) {
  const int n = int(a.size());
  if (n < 8) return std::nullopt;
  std::vector<int> ext{0};  // t = 0: the fluid starts at rest
  for (int i = 1; i + 1 < n; ++i)
    if ((a[i] - a[i - 1]) * (a[i + 1] - a[i]) < 0 || (a[i] == a[i - 1] && a[i + 1] != a[i]))
      ext.push_back(i);
  // Persistence: drop the adjacent pair of extrema closest in value while it is a wiggle.
  const auto [lo, hi] = std::minmax_element(a.begin(), a.end());
  const double thr = 0.1 * (*hi - *lo);
  for (;;) {
    int best = -1;
    double bd = thr;
    for (size_t j = 1; j + 1 < ext.size(); ++j) {
      const double d = std::abs(a[ext[j]] - a[ext[j + 1]]);
      if (d < bd) bd = d, best = int(j);
    }
    if (best < 0) break;
    ext.erase(ext.begin() + best, ext.begin() + best + 2);
  }
  // A last extremum that differs little from the one before is not yet a swing.
  if (ext.size() >= 2 && std::abs(a[ext.back()] - a[ext[ext.size() - 2]]) < thr) ext.pop_back();
  if (ext.size() < 2) return std::nullopt;
  return 2 * (t[ext.back()] - t[ext.front()]) / double(ext.size() - 1);
}

void checksum::add(const void* p, std::size_t bytes) {
  const auto* b = static_cast<const unsigned char*>(p);
  for (std::size_t i = 0; i < bytes; ++i) h = (h ^ b[i]) * 1099511628211ull;
}

std::string checksum::hex() const {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

double peak_rss_mb() {
  rusage r{};
  getrusage(RUSAGE_SELF, &r);
  return r.ru_maxrss / 1024.0;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

}  // namespace ff
