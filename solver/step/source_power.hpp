// lattice_sources::power: the energy the fluid gains at the sources per unit time, the work of
// the projection's pressure through the sweeps (S^-1 p, (50)) and, with convection, the kinetic
// energy the flow carries in (its declaration in sources.hpp says which and why).
#pragma once
#include <algorithm>
#include <vector>

#include "solver/step/sources.hpp"

namespace ff {

template <class T>
double lattice_sources<T>::power(const T* p, const vec_view<T>& u, const plane_sum& sum) const {
  if (!p)
    return std::all_of(state_.q.begin(), state_.q.end(), [](double q) { return q == 0; }) ? 0.0
                                                                                          : NAN;
  std::vector<double>& v = planes_;
  v.assign(g_.n, 0.0);
  const auto kinetic = [&](index_t a) {
    const double x = u.c[0][a], y = u.c[1][a], z = u.c[2][a];
    return 0.5 * carried_ * (x * x + y * y + z * z);
  };
  // S^-1 p at node (i, j, k), S the sweeps' viscous part prod_c (I - a delta_cc)^-1 of (50): the
  // projection corrects the swept field, so the work its p does at the sources is S^-1 p's.
  const double w1[3] = {-sweep_a_, 1 + 2 * sweep_a_, -sweep_a_};
  const auto swept = [&](int i, int j, int k) {
    double s = 0;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          s += w1[dx + 1] * w1[dy + 1] * w1[dz + 1] *
               double(p[g_.at(wrap(i + dx, g_.n), wrap(j + dy, g_.n), wrap(k + dz, g_.n))]);
    return s;
  };
  double lone = 0;  // the lone sources' sum: their uniform sink
  for (std::size_t j = 0; j < size(); ++j) {
    const double Q = state_.q[j];
    if (!spec_[j].paired) lone += Q;
    for (int side = 0; side < (spec_[j].paired ? 2 : 1); ++side) {
      const source_support& sp = side ? back_[j] : at_[j];
      for (std::size_t e = 0; e < sp.w.size(); ++e)
        if (sp.k[e] >= lo_ && sp.k[e] < hi_)
          v[sp.k[e]] +=
              (side ? -Q : Q) * sp.w[e] *
              (swept(sp.i[e], sp.j[e], sp.k[e]) + kinetic(g_.at(sp.i[e], sp.j[e], sp.k[e])));
    }
  }
  // The uniform sink's: the box's sum of S^-1 p is that of p (each factor keeps a line's sum).
  const double per_node = 1.0 / (double(g_.n) * g_.n * g_.n);
  for (int k = lo_; lone != 0 && k < hi_; ++k)
    for (int y = 0; y < g_.n; ++y)
      for (int x = 0; x < g_.n; ++x) {
        const index_t a = g_.at(x, y, k);
        v[k] -= lone * per_node * (double(p[a]) + kinetic(a));
      }
  return sum(v);
}

}  // namespace ff
