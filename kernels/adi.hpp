// The ADI sweeps (50): rho((u^s - u^{s-1})/dt + u_s^n D0_s u^s) = mu D+_s D-_s u^s, s = x, y, z.
// Each lattice line parallel to e_s is a periodic tridiagonal system; the three velocity
// components on a line share its coefficients.
#pragma once
#include "kernels/tridiag.hpp"
#include "layout/grid.hpp"

namespace ff {

// nu = mu dt / (rho h^2) (viscosity), gamma = dt / (2h) (convection by u_s^n).
template <class T>
struct adi_coeffs {
  T nu, gamma;
};

// Line `o, p` along axis: o is the outer index of the range (k for x- and y-lines, j for
// z-lines), p the other one. Returns the first element; *stride is the step along the line.
inline index_t line_start(const grid_shape& g, int axis, int o, int p, index_t* stride) {
  switch (axis) {
    case 0:
      *stride = 1;
      return g.at(0, p, o);
    case 1:
      *stride = g.sy;
      return g.at(p, 0, o);
    default:
      *stride = g.sz;
      return g.at(p, o, 0);
  }
}

namespace ref {

// Sweep along axis (0, 1, 2) for the lines with outer index o0 <= o < o1: z-planes k for the
// x- and y-sweeps, rows j for the z-sweep. conv is u_axis^n. scratch holds 7n values.
template <class T>
void adi_sweep(int axis, const adi_coeffs<T>& cf, const T* conv, const vec_view<T>& u, T* scratch,
               int o0 = 0, int o1 = -1) {
  const grid_shape& g = u.g;
  const int n = g.n;
  if (o1 < 0) o1 = n;
  T *a = scratch, *b = a + n, *c = b + n, *d = c + n, *work = d + n;
  for (int o = o0; o < o1; ++o)
    for (int p = 0; p < n; ++p) {
      index_t st;
      const index_t q0 = line_start(g, axis, o, p, &st);
      for (int m = 0; m < n; ++m) {
        const T w = conv[q0 + m * st];
        a[m] = -cf.nu - cf.gamma * w;
        b[m] = T(1) + T(2) * cf.nu;
        c[m] = -cf.nu + cf.gamma * w;
      }
      periodic_tridiag_factor(n, a, b, c, work);
      for (int s = 0; s < 3; ++s) {
        for (int m = 0; m < n; ++m) d[m] = u.c[s][q0 + m * st];
        periodic_tridiag_solve(n, a, c, work, d);
        for (int m = 0; m < n; ++m) u.c[s][q0 + m * st] = d[m];
      }
    }
}

}  // namespace ref
}  // namespace ff
