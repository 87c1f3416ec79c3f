// A source's support on the lattice, and the small dense solve of the loads' strengths
// (sources.hpp: a handful of unknowns a step).
#pragma once
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "kernels/delta.hpp"

namespace ff {

// Solves M x = rhs (n x n, row-major; x holds rhs) by Gaussian elimination with partial
// pivoting; false if M is singular.
inline bool gauss(std::vector<double> M, std::vector<double>& x, std::size_t n) {
  for (std::size_t c = 0; c < n; ++c) {
    std::size_t piv = c;
    for (std::size_t r = c + 1; r < n; ++r)
      if (std::abs(M[r * n + c]) > std::abs(M[piv * n + c])) piv = r;
    if (M[piv * n + c] == 0) return false;
    for (std::size_t k = 0; k < n; ++k) std::swap(M[c * n + k], M[piv * n + k]);
    std::swap(x[c], x[piv]);
    for (std::size_t r = c + 1; r < n; ++r) {
      const double f = M[r * n + c] / M[c * n + c];
      for (std::size_t k = c; k < n; ++k) M[r * n + k] -= f * M[c * n + k];
      x[r] -= f * x[c];
    }
  }
  for (std::size_t c = n; c-- > 0;) {
    for (std::size_t k = c + 1; k < n; ++k) x[c] -= M[c * n + k] * x[k];
    x[c] /= M[c * n + c];
  }
  return true;
}

// A source's support: the lattice nodes of its delta_h widened m times (phi(r / m) / m per axis,
// the cosine kernel, 4m nodes), each node's weight, summing to 1 over each of the 8 parity
// sub-lattices' share 1/8 (so that the Poisson solve's null modes hold a source's net rate
// alone). Nodes in plane order.
struct source_support {
  std::vector<int> i, j, k;
  std::vector<double> w;
};
inline source_support make_support(const double* x, double h, int n, int m) {
  int base[3];
  std::vector<double> wt[3];
  for (int d = 0; d < 3; ++d) {
    const double s = x[d] / (h * m);  // in units of m h
    base[d] = int(std::floor(x[d] / h)) - 2 * m + 1;
    for (int a = 0; a < 4 * m; ++a)
      wt[d].push_back(ref::phi(kernel_kind::cosine, s - double(base[d] + a) / m) / m);
  }
  source_support sp;
  double cls[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (int c = 0; c < 4 * m; ++c)
    for (int b = 0; b < 4 * m; ++b)
      for (int a = 0; a < 4 * m; ++a) {
        const double w = wt[0][a] * wt[1][b] * wt[2][c];
        if (w == 0) continue;
        const int I = base[0] + a, J = base[1] + b, K = base[2] + c;
        sp.i.push_back(((I % n) + n) % n), sp.j.push_back(((J % n) + n) % n);
        sp.k.push_back(((K % n) + n) % n), sp.w.push_back(w);
        cls[(I & 1) + 2 * (J & 1) + 4 * (K & 1)] += w;
      }
  for (std::size_t q = 0; q < sp.w.size(); ++q) {  // (the class of the unwrapped node: n even)
    const int c = (sp.i[q] & 1) + 2 * (sp.j[q] & 1) + 4 * (sp.k[q] & 1);
    sp.w[q] *= 0.125 / cls[c];
  }
  return sp;
}

}  // namespace ff
