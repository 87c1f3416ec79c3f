// The chamber of a scene ([chamber] fibers = I): a [[fibers]] table of closed rings stacked
// along the chamber's axis in the order of their fiber ids, the first and the last closing it.
// Each ring's centroid and vector area (its fiber's values, on the rank that owns it, to rank 0
// in fiber order; then to every rank), the volume as the stack of frusta between consecutive
// rings, V = sum h / 3 (A_i + A_i+1 + sqrt(A_i A_i+1)) with h the rise along the rings' mean
// normal (exact for a chamber of revolution whose rings are circles), and the fluid's pressure
// averaged over the lattice nodes inside it farther than 2h from its wall (the band where the
// interaction smears the wall's pressure jump; each rank its planes, summed in plane order).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <vector>

#include "solver/ranks/ib_solver.hpp"

namespace ff {

template <class T>
struct chamber_probe {
  int table = -1;  // the [[fibers]] table (-1: no chamber)
  const std::vector<group_init>& init;
  std::vector<double> v, ring;  // per ring, in id order: cx cy cz ax ay az (every rank)

  bool on() const { return table >= 0; }
  // The chamber's volume and the pressure inside, NaN until a step makes p (collective).
  void measure(ib_solver<T>& s, double& volume, double& pressure) {
    rings(s);
    volume = 0;
    const std::size_t nr = ring.size() / 6;
    for (std::size_t i = 0; i + 1 < nr; ++i) {
      const double *a = &ring[6 * i], *b = &ring[6 * i + 6];
      double n[3] = {a[3] + b[3], a[4] + b[4], a[5] + b[5]};
      const double nn = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      const double A0 = area(a), A1 = area(b);
      if (nn == 0) continue;
      const double h = ((b[0] - a[0]) * n[0] + (b[1] - a[1]) * n[1] + (b[2] - a[2]) * n[2]) / nn;
      volume += std::abs(h) / 3 * (A0 + A1 + std::sqrt(A0 * A1));
    }
    pressure = inside_pressure(s);
  }

 private:
  static double area(const double* r) { return std::sqrt(r[3] * r[3] + r[4] * r[4] + r[5] * r[5]); }
  // Every ring's centroid and vector area, in fiber-id order, on every rank.
  void rings(ib_solver<T>& s) {
    std::map<long, std::vector<double>> by_id;
    for (std::size_t g = 0; g < init.size(); ++g) {
      if (init[g].entry != table) continue;
      const int np = init[g].np;
      s.fiber_values(
          int(g), 6,
          [&](int, const double* a, const double*, int, double* out, const fiber_group<T>&, int) {
            double c[3] = {0, 0, 0}, va[3] = {0, 0, 0};
            for (int k = 0; k < np; ++k)
              for (int d = 0; d < 3; ++d) c[d] += a[d * np + k] / np;
            for (int k = 0; k < np; ++k) {
              const int k1 = (k + 1) % np;
              const double x0[3] = {a[k] - c[0], a[np + k] - c[1], a[2 * np + k] - c[2]};
              const double x1[3] = {a[k1] - c[0], a[np + k1] - c[1], a[2 * np + k1] - c[2]};
              va[0] += (x0[1] * x1[2] - x0[2] * x1[1]) / 2,
                  va[1] += (x0[2] * x1[0] - x0[0] * x1[2]) / 2;
              va[2] += (x0[0] * x1[1] - x0[1] * x1[0]) / 2;
            }
            std::copy(c, c + 3, out), std::copy(va, va + 3, out + 3);
          },
          v);
      for (std::size_t l = 0; 6 * l + 6 <= v.size(); ++l)  // (rank 0's: every fiber's)
        by_id[init[g].ids[l]].assign(v.begin() + 6 * l, v.begin() + 6 * l + 6);
    }
    ring.clear();
    for (const auto& [id, r] : by_id) ring.insert(ring.end(), r.begin(), r.end());
    if (slabs* w = s.mpi()) {  // rank 0's rings to every rank, bit for bit
      std::string bytes(ring.size() * sizeof(double), '\0');
      if (!ring.empty()) std::memcpy(bytes.data(), ring.data(), bytes.size());
      w->broadcast(bytes, 0);
      ring.resize(bytes.size() / sizeof(double));
      if (!ring.empty()) std::memcpy(ring.data(), bytes.data(), bytes.size());
    }
  }
  // Whether x lies inside a frustum between two consecutive rings (circles of their areas
  // about the axis through their centroids), farther than `margin` from its side.
  bool inside(const double* p, double margin) const {
    const std::size_t nr = ring.size() / 6;
    for (std::size_t i = 0; i + 1 < nr; ++i) {
      const double *a = &ring[6 * i], *b = &ring[6 * i + 6];
      const double d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
      const double L2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
      const double q[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
      const double t = L2 > 0 ? (q[0] * d[0] + q[1] * d[1] + q[2] * d[2]) / L2 : -1;
      if (t < 0 || t > 1) continue;
      const double r = std::sqrt(area(a) / M_PI) * (1 - t) + std::sqrt(area(b) / M_PI) * t - margin;
      if (r <= 0) continue;
      const double e[3] = {q[0] - t * d[0], q[1] - t * d[1], q[2] - t * d[2]};
      if (e[0] * e[0] + e[1] * e[1] + e[2] * e[2] < r * r) return true;
    }
    return false;
  }
  // Over the nodes of the rings' bounding box, 2h or more inside the wall (in the rings' unwrapped
  // coordinates; each node read at its image in the box), this rank's planes.
  double inside_pressure(ib_solver<T>& s) {
    if (!s.pressure_known()) return NAN;  // no step made p (or the streamed schedule's)
    const T* p = s.pressure();  // (collective: the divergence-free pair's is made on a read)
    const grid_shape& g = s.shape();
    const double h = 1.0 / g.n;
    std::vector<double> sum(g.n, 0.0), count(g.n, 0.0);
    double lo[3] = {1e30, 1e30, 1e30}, hi[3] = {-1e30, -1e30, -1e30};
    for (std::size_t i = 0; 6 * i < ring.size(); ++i)
      for (int d = 0; d < 3; ++d) {
        const double r = std::sqrt(area(&ring[6 * i]) / M_PI);
        lo[d] = std::min(lo[d], ring[6 * i + d] - r), hi[d] = std::max(hi[d], ring[6 * i + d] + r);
      }
    int n0[3], n1[3];
    for (int d = 0; d < 3; ++d)
      n0[d] = int(std::floor(lo[d] / h)),
      n1[d] = std::min(int(std::ceil(hi[d] / h)), n0[d] + g.n - 1);
    const auto wrap = [&](int m) { return ((m % g.n) + g.n) % g.n; };
    if (ring.size() >= 12)
      for (int kk = n0[2]; kk <= n1[2]; ++kk) {
        const int k = wrap(kk);
        if (k < s.parts().k0() || k >= s.parts().k1()) continue;
        for (int jj = n0[1]; jj <= n1[1]; ++jj)
          for (int ii = n0[0]; ii <= n1[0]; ++ii) {
            const double x[3] = {ii * h, jj * h, kk * h};
            if (inside(x, 2 * h)) sum[k] += double(p[g.at(wrap(ii), wrap(jj), k)]), count[k] += 1;
          }
      }
    s.parts().plane_values(sum), s.parts().plane_values(count);
    double a = 0, c = 0;
    for (int k = 0; k < g.n; ++k) a += sum[k], c += count[k];
    return c > 0 ? a / c : NAN;
  }
};

}  // namespace ff
