#include "solver/output/summary.hpp"

#include <malloc.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

namespace ff {

namespace {

// Least squares of a on the basis (1, t, e^{-g t} cos w t, e^{-g t} sin w t); returns the
// residual sum of squares.
double fit_rss(const std::vector<double>& t, const std::vector<double>& a, int i0, double w,
               double g) {
  double M[4][5] = {};
  for (size_t i = i0; i < a.size(); ++i) {
    const double s = t[i] - t[i0], e = std::exp(-g * s);
    const double b[4] = {1, s, e * std::cos(w * s), e * std::sin(w * s)};
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) M[r][c] += b[r] * b[c];
      M[r][4] += b[r] * a[i];
    }
  }
  double yy = 0;
  for (size_t i = i0; i < a.size(); ++i) yy += a[i] * a[i];
  double c[4];
  for (int k = 0; k < 4; ++k) {  // Gaussian elimination with partial pivoting
    int piv = k;
    for (int r = k + 1; r < 4; ++r)
      if (std::abs(M[r][k]) > std::abs(M[piv][k])) piv = r;
    std::swap(M[k], M[piv]);
    if (std::abs(M[k][k]) < 1e-300) return INFINITY;
    for (int r = k + 1; r < 4; ++r) {
      const double f = M[r][k] / M[k][k];
      for (int cc = k; cc < 5; ++cc) M[r][cc] -= f * M[k][cc];
    }
  }
  for (int k = 3; k >= 0; --k) {
    c[k] = M[k][4];
    for (int cc = k + 1; cc < 4; ++cc) c[k] -= M[k][cc] * c[cc];
    c[k] /= M[k][k];
  }
  double fit = 0;  // rss = yy - c . (B^T a) for the least-squares solution
  for (size_t i = i0; i < a.size(); ++i) {
    const double s = t[i] - t[i0], e = std::exp(-g * s);
    const double v = c[0] + c[1] * s + c[2] * e * std::cos(w * s) + c[3] * e * std::sin(w * s);
    fit += (a[i] - v) * (a[i] - v);
  }
  (void)yy;
  return fit;
}

}  // namespace

std::optional<double> estimate_period(const std::vector<double>& t, const std::vector<double>& a) {
  const int n = int(a.size());
  if (n < 16) return std::nullopt;
  // Skip the start-up: fit from the first local extremum after t = 0.
  int i0 = 1;
  while (i0 + 1 < n && (a[i0] - a[i0 - 1]) * (a[i0 + 1] - a[i0]) > 0) ++i0;
  if (n - i0 < 16) return std::nullopt;
  const double span = t[n - 1] - t[i0];
  double mean = 0, var = 0;
  for (int i = i0; i < n; ++i) mean += a[i] / (n - i0);
  for (int i = i0; i < n; ++i) var += (a[i] - mean) * (a[i] - mean);
  double best = INFINITY, bestT = 0, bestG = 0;
  auto search = [&](double T0, double T1, double G0, double G1, int NT, int NG) {
    for (int it = 0; it < NT; ++it) {
      const double T = T0 + (T1 - T0) * it / (NT - 1);
      for (int ig = 0; ig < NG; ++ig) {
        const double g = std::max(0.0, G0 + (G1 - G0) * ig / (NG - 1));
        const double rss = fit_rss(t, a, i0, 2 * M_PI / T, g);
        if (rss < best) best = rss, bestT = T, bestG = g;
      }
    }
  };
  search(0.5 * span, 4 * span, 0, 6 / span, 200, 30);  // periods from span/2 to 4 span
  const double dT = 3.5 * span / 199, dG = 6 / span / 29;
  search(bestT - 2 * dT, bestT + 2 * dT, bestG - 2 * dG, bestG + 2 * dG, 81, 41);
  // A period at the edge of the search or a poor fit is not a measured vibration.
  if (!(best < 0.05 * var) || bestT <= span * 0.5 + dT || bestT >= 4 * span - dT)
    return std::nullopt;
  return bestT;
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

// VmHWM of this process's own address space: unlike getrusage's ru_maxrss it does not carry
// over, through exec, the parent's resident size (a process spawned by a large one).
double peak_rss_mb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;  // kB
  rusage r{};
  getrusage(RUSAGE_SELF, &r);
  return r.ru_maxrss / 1024.0;
}

namespace {
std::size_t heap_peak_ = 0;
}
std::size_t note_heap() {
  const struct mallinfo2 m = mallinfo2();
  const std::size_t now = m.uordblks + m.hblkhd;  // small blocks, and mmapped ones (the arrays)
  heap_peak_ = std::max(heap_peak_, now);
  return now;
}
std::size_t heap_peak() { return heap_peak_; }

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

std::string version() { return FF_VERSION; }

}  // namespace ff
