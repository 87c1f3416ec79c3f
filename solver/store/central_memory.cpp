// The central memory of a streamed step in files, counted as streamed_lattice allocates it.
#include "solver/store/central_memory.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "kernels/adi.hpp"
#include "kernels/poisson.hpp"
#include "solver/scene/scene.hpp"

namespace ff {

std::size_t parse_size(const std::string& s) {
  std::size_t i = 0;
  double v = 0;
  auto digit = [&](std::size_t k) {
    return k < s.size() && std::isdigit(static_cast<unsigned char>(s[k]));
  };
  while (digit(i)) v = v * 10 + (s[i++] - '0');
  if (i > 0 && i + 1 < s.size() && s[i] == '.' && digit(i + 1))
    for (double f = 0.1; digit(++i); f /= 10) v += f * (s[i] - '0');
  const std::string unit = s.substr(i);
  const double m = unit.empty()                 ? 1
                   : unit == "K" || unit == "k" ? 1024.0
                   : unit == "M"                ? 1048576.0
                   : unit == "G"                ? 1073741824.0
                                                : -1;
  if (i == 0 || m < 0 || v <= 0)
    throw input_error("--central-memory must be a size like 64M or 1G, got '" + s + "'");
  if (unit.empty())
    throw input_error("--central-memory needs a unit, K, M or G (64M, 1.5G), got '" + s + "'");
  return std::size_t(v * m);
}

// Rounded up to 3 significant digits, so that the size printed is one that works and
// within 1% of the smallest.
std::string format_size(std::size_t b) {
  char buf[40];
  auto up = [](double v, double q) { return std::ceil(v * q) / q; };
  const double g = double(b) / (1 << 30), m = double(b) / (1 << 20);
  if (b >= (std::size_t(1) << 30))
    std::snprintf(buf, sizeof buf, "%.2fG", up(g, 100));
  else if (b >= (std::size_t(1) << 20))
    std::snprintf(buf, sizeof buf,
                  m < 10    ? "%.2fM"
                  : m < 100 ? "%.1fM"
                            : "%.0fM",
                  up(m, m < 10    ? 100
                        : m < 100 ? 10
                                  : 1));
  else
    std::snprintf(buf, sizeof buf, "%.0fK", up(double(b) / 1024, 1));
  return buf;
}

namespace {
template <class T>
std::size_t bytes_of(int n, int ring, int threads) {
  const grid_shape g = make_shape<T>(n);
  const spectrum<T> one(n, 0);
  const zsystem<T> zs(n, T(1));
  const std::size_t pb = g.sz * sizeof(T), sb = one.cplane * 2 * sizeof(T);
  const std::size_t tb = std::size_t(n) * zs.ld * sizeof(T), rec = 4096;
  auto round = [&](std::size_t b) { return (b + rec - 1) / rec * rec; };
  // The store: u^n, u (3 each), cp, z, the pressure, the spectrum, two tables; 8 write buffers
  // and the two readers' bounce buffers of the largest record.
  const std::size_t rmax = round(std::max({pb, sb, tb}));
  std::size_t b = std::size_t(ring) * (9 * pb + sb + 2 * tb) + (8 + 2) * rmax;
  const int block = std::max(2, std::min(8, (ring - 4) / 2 / 2 * 2));
  int bw = 8;
  while (bw < 2 * block + 4) bw *= 2;
  b += (11 + bw + 2 + 2) * pb;  // z sums, y, x_0, the pressure window and seam, divergences
  b += std::size_t(threads) * adi_scratch_size<T>(n) * sizeof(T);
  b += 2 * (2 * tb + 2 * std::size_t(n) * zs.nxc * sizeof(T)) +
       4 * std::size_t(n) * zs.nxc * 2 * sizeof(T);
  b += 4 * tb + sb;  // the zsystems' b and zi, the plans' spectrum plane
  return b;
}
}  // namespace

std::size_t central_bytes(int n, std::size_t elem, int ring, int threads) {
  return elem == 4 ? bytes_of<float>(n, ring, threads) : bytes_of<double>(n, ring, threads);
}

int ring_for(int n, std::size_t elem, int threads, std::size_t limit) {
  if (n % 8 != 0)
    throw input_error(
        "--central-memory needs a grid divisible by 8 (rings of b planes, b a power of "
        "two dividing N, at least 8); grid " +
        std::to_string(n) + " is not");
  int best = 0;
  for (int b = 8; b <= n && n % b == 0; b *= 2)
    if (central_bytes(n, elem, b, threads) <= limit) best = b;
  if (best == 0)
    throw input_error("--central-memory " + format_size(limit) +
                      " is too small for the circular "
                      "buffers of grid " +
                      std::to_string(n) + ": the smallest that works is " +
                      format_size(central_bytes(n, elem, 8, threads)) + " (8 planes per array)");
  return best;
}

}  // namespace ff
