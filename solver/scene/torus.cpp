// The torus of the paper's Results section, built as NOTES.md describes.
#include <cmath>

#include "solver/scene/setup.hpp"

namespace ff {
namespace {

struct helix {
  double R, r;
  int sign;      // pitch: theta = sign (m/n) phi
  double ratio;  // m / n
  double speed(double phi) const {
    const double th = sign * ratio * phi, w = R + r * std::cos(th);
    return std::sqrt(w * w + ratio * ratio * r * r);
  }
};

// Arc length s(phi) on a fine table; returns phi_k with s(phi_k) = k L / np.
std::vector<double> arc_length_points(const helix& hx, double phi_end, int np, double& L) {
  const int M = 200000;
  std::vector<double> s(M + 1, 0.0);
  const double dphi = phi_end / M;
  for (int i = 0; i < M; ++i) {  // Simpson on each sub-interval
    const double a = i * dphi;
    s[i + 1] = s[i] + dphi / 6 * (hx.speed(a) + 4 * hx.speed(a + dphi / 2) + hx.speed(a + dphi));
  }
  L = s[M];
  std::vector<double> phi(np);
  int i = 0;
  for (int k = 0; k < np; ++k) {
    const double target = L * k / np;
    while (s[i + 1] < target) ++i;
    phi[k] = (i + (target - s[i]) / (s[i + 1] - s[i])) * dphi;
  }
  return phi;
}

double helix_length(const helix& hx, double phi_end) {
  double L;
  arc_length_points(hx, phi_end, 1, L);
  return L;
}

group_init build_layer(const torus_spec& t, int N, double r, int sign, int layer) {
  const double h = 1.0 / N, c = 0.5;
  const helix hx{t.major_radius, r, sign, double(t.m) / t.n};
  const double phi_end = 2 * M_PI * t.n;
  const double L = helix_length(hx, phi_end);
  group_init g;
  g.np = std::max(1, int(std::lround(L / (t.spacing * h) / t.m))) * t.m;  // a multiple of m
  const double area = 4 * M_PI * M_PI * t.major_radius * r;
  g.nf = std::max(3, int(std::lround(area / (L * t.spacing * h))));
  g.ds = L / g.np;
  g.dq = area / (g.nf * L);  // the layer's true transverse spacing
  g.law = {t.law, t.stiffness, t.rest_length};
  g.layer = layer;
  g.activation = t.activation;
  g.wrap_shift = -sign * g.np / t.m;  // fiber nf = fiber 0 turned by -sign 2 pi n / m
  double Lk;
  const std::vector<double> phi0 = arc_length_points(hx, phi_end, g.np, Lk);
  g.x.resize(size_t(g.np) * g.nf), g.y.resize(g.x.size()), g.z.resize(g.x.size());
  for (int l = 0; l < g.nf; ++l)
    for (int k = 0; k < g.np; ++k) {
      // fiber l: theta = sign (m/n) phi + 2 pi l / nf, i.e. fiber 0 turned by -sign (n/m) c_l
      const double phi = phi0[k] - sign * (double(t.n) / t.m) * 2 * M_PI * l / g.nf;
      const double th = sign * hx.ratio * phi0[k];
      const double rho = r * (1 - t.amplitude * std::cos(t.wavenumber * phi));
      const double w = t.major_radius + rho * std::cos(th);
      const size_t q = size_t(k) * g.nf + l;
      g.x[q] = c + w * std::cos(phi), g.y[q] = c + w * std::sin(phi),
      g.z[q] = c + rho * std::sin(th);
    }
  return g;
}

}  // namespace

std::vector<group_init> build_torus(const torus_spec& t, int N) {
  const double h = 1.0 / N;
  return {build_layer(t, N, t.minor_radius, +1, 0),
          build_layer(t, N, t.minor_radius - t.layer_gap * h, -1, 1)};
}

}  // namespace ff
