// The fluid's body force of a scene, f(x) = a cos(2 pi k.x + phase) at the lattice nodes
// x = (i, j, k) h, added at (49) with the fibers' force: u += scale f, a plane at a time. The
// cosine as the real part of a product of per-axis tables, e^{2 pi i k_x x} e^{2 pi i k_y y}
// e^{i (2 pi k_z z + phase)}: the same values in every schedule, part and thread.
#pragma once
#include <cmath>
#include <complex>
#include <vector>

#include "layout/grid.hpp"
#include "solver/scene/scene.hpp"

namespace ff {

class body_force {
 public:
  body_force(const body_force_spec& b, int n) : b_(b) {
    if (!b.on()) return;
    for (int c = 0; c < 3; ++c) {
      axis_[c].resize(n);
      for (int i = 0; i < n; ++i) {
        const double a = 2 * M_PI * double(b.wavenumber[c]) * i / n + (c == 2 ? b.phase : 0.0);
        axis_[c][i] = {std::cos(a), std::sin(a)};
      }
    }
  }
  bool on() const { return b_.on(); }
  // Plane k of u += scale f.
  template <class T>
  void add(const vec_view<T>& u, int k, T scale) const {
    const grid_shape& g = u.g;
    for (int j = 0; j < g.n; ++j) {
      const std::complex<double> yz = axis_[1][j] * axis_[2][k];
      for (int c = 0; c < 3; ++c) {
        if (b_.amplitude[c] == 0) continue;
        T* row = u.c[c] + g.at(0, j, k);
        for (int i = 0; i < g.n; ++i)
          row[i] += scale * T(b_.amplitude[c] * (axis_[0][i] * yz).real());
      }
    }
  }

 private:
  body_force_spec b_;
  std::vector<std::complex<double>> axis_[3];
};

}  // namespace ff
