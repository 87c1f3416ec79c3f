// Chamber volumes from the layers' quad meshes, and the bump amplitude of the torus: sums over
// the fibers in fiber order of each fiber's part (the same bits whoever computes the parts).
#include <cmath>

#include "solver/scene/setup.hpp"

namespace ff {

namespace {
double tet(const double* a, const double* b, const double* c) {  // a . (b x c)
  return a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) +
         a[2] * (b[0] * c[1] - b[1] * c[0]);
}
// Point k (periodic) of a fiber's points (x, y, z blocks of np), from the box centre.
void at(const double* f, int np, int k, double p[3]) {
  k = ((k % np) + np) % np;
  p[0] = f[k] - 0.5, p[1] = f[np + k] - 0.5, p[2] = f[2 * np + k] - 0.5;
}
// A layer's fiber l of (x, y, z, ld) as blocks of np.
void fiber_of(const group_init& g, const double* x, const double* y, const double* z, int ld, int l,
              std::vector<double>& f) {
  f.resize(3 * g.np);
  for (int k = 0; k < g.np; ++k) {
    const size_t q = size_t(k) * ld + l;
    f[k] = x[q], f[g.np + k] = y[q], f[2 * g.np + k] = z[q];
  }
}
}  // namespace

double fiber_volume6(int np, const double* a, const double* b, int shift) {
  double vol = 0;
  for (int k = 0; k < np; ++k) {
    double p00[3], p01[3], p10[3], p11[3];
    at(a, np, k, p00), at(a, np, k + 1, p01), at(b, np, k + shift, p10);
    at(b, np, k + 1 + shift, p11);
    vol += tet(p00, p10, p11) + tet(p00, p11, p01);
  }
  return vol;
}

void fiber_bump(const torus_spec& t, int np, const double* a, double& num, double& den) {
  num = den = 0;
  for (int k = 0; k < np; ++k) {
    const double dx = a[k] - 0.5, dy = a[np + k] - 0.5, dz = a[2 * np + k] - 0.5;
    const double w = std::hypot(dx, dy) - t.major_radius;
    const double c = std::cos(t.wavenumber * std::atan2(dy, dx));
    num += std::hypot(w, dz) * c;
    den += c * c;
  }
}

double layer_volume(const group_init& g, const double* x, const double* y, const double* z,
                    int ld) {
  std::vector<double> a, b;
  double vol = 0;
  for (int l = 0; l < g.nf; ++l) {
    fiber_of(g, x, y, z, ld, l, a), fiber_of(g, x, y, z, ld, (l + 1) % g.nf, b);
    vol += fiber_volume6(g.np, a.data(), b.data(), l + 1 == g.nf ? g.wrap_shift : 0);
  }
  return std::abs(vol) / 6;
}

double bump_amplitude(const torus_spec& t, const group_init& g, const double* x, const double* y,
                      const double* z, int ld) {
  std::vector<double> a;
  double num = 0, den = 0;
  for (int l = 0; l < g.nf; ++l) {
    double n, d;
    fiber_of(g, x, y, z, ld, l, a), fiber_bump(t, g.np, a.data(), n, d);
    num += n, den += d;
  }
  return den > 0 ? num / den : 0.0;
}

}  // namespace ff
