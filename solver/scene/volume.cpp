// Chamber volumes from the layers' quad meshes, and the bump amplitude of the torus.
#include <cmath>

#include "solver/scene/setup.hpp"

namespace ff {

double layer_volume(const group_init& g, const double* x, const double* y, const double* z,
                    int ld) {
  auto P = [&](int l, int k, double p[3]) {
    if (l == g.nf) l = 0, k += g.wrap_shift;  // the mesh closes with an index shift
    k = ((k % g.np) + g.np) % g.np;
    const size_t q = size_t(k) * ld + l;
    p[0] = x[q] - 0.5, p[1] = y[q] - 0.5, p[2] = z[q] - 0.5;
  };
  auto tet = [](const double* a, const double* b, const double* c) {  // a . (b x c)
    return a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) +
           a[2] * (b[0] * c[1] - b[1] * c[0]);
  };
  double vol = 0;
  for (int l = 0; l < g.nf; ++l)
    for (int k = 0; k < g.np; ++k) {
      double p00[3], p01[3], p10[3], p11[3];
      P(l, k, p00), P(l, k + 1, p01), P(l + 1, k, p10), P(l + 1, k + 1, p11);
      vol += tet(p00, p10, p11) + tet(p00, p11, p01);
    }
  return std::abs(vol) / 6;
}

double bump_amplitude(const torus_spec& t, const group_init& g, const double* x, const double* y,
                      const double* z, int ld) {
  double num = 0, den = 0;
  for (int k = 0; k < g.np; ++k)
    for (int l = 0; l < g.nf; ++l) {
      const size_t q = size_t(k) * ld + l;
      const double dx = x[q] - 0.5, dy = y[q] - 0.5, dz = z[q] - 0.5;
      const double w = std::hypot(dx, dy) - t.major_radius;
      const double c = std::cos(t.wavenumber * std::atan2(dy, dx));
      num += std::hypot(w, dz) * c;
      den += c * c;
    }
  return den > 0 ? num / den : 0.0;
}

}  // namespace ff
