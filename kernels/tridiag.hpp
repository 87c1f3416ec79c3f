// Periodic tridiagonal systems a_j x_{j-1} + b_j x_j + c_j x_{j+1} = d_j (j modulo n), the
// lines of the ADI sweeps (50) and of the Fourier-Toeplitz z-solves (53). The periodicity is
// removed as in (80)-(85): x_j = y_j + x_0 z_j on j = 1..n-1, then one scalar equation for x_0.
#pragma once

namespace ff::ref {

// Factor once per line (coefficients shared by all right-hand sides). work holds 3n values:
// [0, n) 1/pivot, [n, 2n) c_j/pivot, [2n, 3n) z_j with work[2n] = 1/(x_0 equation's pivot).
// singular: the system has the constants as null space (consistent data): x_0 := 0.
template <class T>
void periodic_tridiag_factor(int n, const T* a, const T* b, const T* c, T* work,
                             bool singular = false) {
  T* minv = work;
  T* cp = work + n;
  T* z = work + 2 * n;
  minv[1] = T(1) / b[1];
  cp[1] = c[1] * minv[1];
  for (int j = 2; j < n; ++j) {
    minv[j] = T(1) / (b[j] - a[j] * cp[j - 1]);
    cp[j] = c[j] * minv[j];
  }
  // z solves the interior system with x_0 = x_n = 1 moved to the right: -a_1, -c_{n-1}.
  for (int j = 1; j < n; ++j) z[j] = T(0);
  z[1] = -a[1];
  z[n - 1] += -c[n - 1];
  z[1] *= minv[1];
  for (int j = 2; j < n; ++j) z[j] = (z[j] - a[j] * z[j - 1]) * minv[j];
  for (int j = n - 2; j >= 1; --j) z[j] -= cp[j] * z[j + 1];
  z[0] = singular ? T(0) : T(1) / (b[0] + a[0] * z[n - 1] + c[0] * z[1]);
}

// Solves in place: d becomes x.
template <class T>
void periodic_tridiag_solve(int n, const T* a, const T* c, const T* work, T* d) {
  const T* minv = work;
  const T* cp = work + n;
  const T* z = work + 2 * n;
  d[1] *= minv[1];
  for (int j = 2; j < n; ++j) d[j] = (d[j] - a[j] * d[j - 1]) * minv[j];
  for (int j = n - 2; j >= 1; --j) d[j] -= cp[j] * d[j + 1];
  const T x0 = (d[0] - a[0] * d[n - 1] - c[0] * d[1]) * z[0];
  d[0] = x0;
  for (int j = 1; j < n; ++j) d[j] += x0 * z[j];
}

}  // namespace ff::ref
