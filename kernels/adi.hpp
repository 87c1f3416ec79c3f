// The ADI sweeps (50): rho((u^s - u^{s-1})/dt + u_s^n D0_s u^s) = mu D+_s D-_s u^s, s = x, y, z.
// Each lattice line parallel to e_s is a periodic tridiagonal system; the three velocity
// components on a line share its coefficients.
#pragma once
#include <algorithm>
#include <tuple>

#include "kernels/simd.hpp"
#include "kernels/tridiag.hpp"
#include "layout/grid.hpp"

namespace ff {

// The scratch holds 6 slots of n x nl (two factor rows cp and z, four transposed planes), each
// one cache line longer than needed: slots a multiple of 4 KiB apart would share L1 sets.
template <class T>
index_t adi_slot(int n) {
  const index_t nl = (n + simd::width<T> - 1) / simd::width<T> * simd::width<T>;
  return index_t(n) * nl + simd::width<T>;
}

// Scratch of either sweep (elements of T).
template <class T>
index_t adi_scratch_size(int n) {
  return 6 * adi_slot<T>(n);
}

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

// One line (o, p) along axis, as a periodic tridiagonal system; scratch holds 8n values. The
// z-lines find x_0 before the back substitution (periodic_tridiag_*_x0first), as the streamed
// step must.
template <class T>
void adi_line(int axis, const adi_coeffs<T>& cf, const T* conv, const vec_view<T>& u, int o, int p,
              T* scratch) {
  const int n = u.g.n;
  T *a = scratch, *b = a + n, *c = b + n, *d = c + n, *work = d + n;
  index_t st;
  const index_t q0 = line_start(u.g, axis, o, p, &st);
  for (int m = 0; m < n; ++m) {
    const T w = conv[q0 + m * st];
    a[m] = -cf.nu - cf.gamma * w;
    b[m] = T(1) + T(2) * cf.nu;
    c[m] = -cf.nu + cf.gamma * w;
  }
  const bool x0_first = axis == 2;
  if (x0_first)
    periodic_tridiag_factor_x0first(n, a, b, c, work);
  else
    periodic_tridiag_factor(n, a, b, c, work);
  for (int s = 0; s < 3; ++s) {
    for (int m = 0; m < n; ++m) d[m] = u.c[s][q0 + m * st];
    if (x0_first)
      periodic_tridiag_solve_x0first(n, a, c, work, d);
    else
      periodic_tridiag_solve(n, a, c, work, d);
    for (int m = 0; m < n; ++m) u.c[s][q0 + m * st] = d[m];
  }
}

// Sweep along axis (0, 1, 2) for the lines with outer index o0 <= o < o1: z-planes k for the
// x- and y-sweeps, rows j for the z-sweep. conv is u_axis^n. scratch: adi_scratch_size<T>(n).
template <class T>
void adi_sweep(int axis, const adi_coeffs<T>& cf, const T* conv, const vec_view<T>& u, T* scratch,
               int o0 = 0, int o1 = -1) {
  if (o1 < 0) o1 = u.g.n;
  for (int o = o0; o < o1; ++o)
    for (int p = 0; p < u.g.n; ++p) adi_line(axis, cf, conv, u, o, p, scratch);
}

}  // namespace ref
namespace simd {

// The coefficients of (50) on lanes: a = -nu - gamma w, b = 1 + 2 nu, c = -nu + gamma w.
template <class T>
struct adi_lane_coef {
  const T* conv;
  index_t cs;
  vec<T> nu, gamma, b;
  std::tuple<vec<T>, vec<T>, vec<T>> operator()(int m, int l) const {
    const vec<T> w = load(conv + m * cs + l);
    return {-nu - gamma * w, b, -nu + gamma * w};
  }
};

// nl lanes starting at conv / d[s], recurrence stride st (both conv and u). correct = false
// (one chunk only, nl <= adi_chunk<T>): the periodic correction is left to the caller, x_0 in
// row 0 of d[s], z in slot 1 of work (row 0 not set): x_m += x_0 z_m for m >= 1. x0_first (the
// z-lines): x_0 from the forward sums, slot 2 of work holding them.
template <class T>
constexpr int adi_chunk = 8 * width<T>;
template <class T>
void adi_lanes(int n, int nl, const adi_coeffs<T>& cf, const T* conv, T* const* d, index_t st,
               T* work, bool correct = true, bool x0_first = false) {
  // Chunks of C lanes: a chunk's factor rows and data (5 x n x C values) stay in L2 even at
  // n = 128, while 4 vectors per step keep enough independent divisions in flight.
  constexpr int C = adi_chunk<T>;
  const index_t slot = adi_slot<T>(n);
  T *cp = work, *z = cp + slot, *acc = z + slot;
  for (int l0 = 0; l0 < nl; l0 += C) {
    const int nc = std::min(C, nl - l0);
    const adi_lane_coef<T> co{conv + l0, st, vec<T>(cf.nu), vec<T>(cf.gamma),
                              vec<T>(T(1) + T(2) * cf.nu)};
    T* dc[3] = {d[0] + l0, d[1] + l0, d[2] + l0};
    lanes_factor_solve(n, nc, co, cp, z, nc, dc, 3, st, correct, x0_first, acc);
  }
}

// Transposes an n (x) by nj (y) block: out[i * ld + j] = in[i + sy j].
template <class T>
void transpose_in(int n, int nj, const T* in, index_t sy, T* out, index_t ld) {
  const int fi = n / 8 * 8, fj = nj / 8 * 8;
  for (int j = 0; j < fj; j += 8)
    for (int i = 0; i < fi; i += 8) {
      if (i + 32 < n)  // the strip's rows, 4 tiles ahead (7% faster at 128^3 than none)
        for (int r = 0; r < 8; ++r) __builtin_prefetch(in + i + 32 + sy * (j + r));
      transpose8(in + i + sy * j, sy, out + index_t(i) * ld + j, ld);
    }
  for (int j = 0; j < nj; ++j)  // the edges left by the 8 x 8 blocks
    for (int i = j < fj ? fi : 0; i < n; ++i) out[index_t(i) * ld + j] = in[i + sy * j];
}

// And back, with the periodic correction of a deferred solve (adi_lanes, correct = false):
// out[i + sy j] = in[i * ld + j] + x_0[j] z[i * ld + j] for i >= 1, x_0 = in row 0.
template <class T>
void transpose_out(int n, int nj, const T* in, index_t ld, const T* z, T* out, index_t sy) {
  const int fi = n / 8 * 8, fj = nj / 8 * 8;
  for (int j = 0; j < fj; j += 8)
    for (int i = 0; i < fi; i += 8)
      transpose8(in + index_t(i) * ld + j, ld, out + i + sy * j, sy, in + j,
                 z + index_t(i) * ld + j, ld, i == 0 ? 1 : 0);
  for (int j = 0; j < nj; ++j)
    for (int i = j < fj ? fi : 0; i < n; ++i) {
      const index_t q = index_t(i) * ld + j;
      out[i + sy * j] = i == 0 ? in[q] : in[q] + in[j] * z[q];
    }
}

// x-lines are contiguous: strips of up to 4 widths of rows are copied transposed (lanes = rows
// j; 8 x 8 blocks transposed in registers), solved as lanes and copied back with the periodic
// correction; a strip's scratch stays in L2. One plane, its nodes at i + sy j: conv = u_x^n,
// in the right-hand sides, out the solutions (out may be in).
template <class T>
void adi_plane_x(const adi_coeffs<T>& cf, int n, index_t sy, const T* conv, const T* const in[3],
                 T* const out[3], T* scratch) {
  constexpr int W = width<T>, S = 4 * W;
  static_assert(S <= adi_chunk<T>, "a strip is one chunk of lanes (deferred correction)");
  const T* src[4] = {conv, in[0], in[1], in[2]};
  const T* z = scratch + adi_slot<T>(n);
  for (int j0 = 0; j0 < n; j0 += S) {
    const int nj = std::min(S, n - j0), nl = (nj + W - 1) / W * W;
    T* tr[4];
    for (int s = 0; s < 4; ++s) {
      tr[s] = scratch + (2 + s) * adi_slot<T>(n);
      transpose_in(n, nj, src[s] + sy * j0, sy, tr[s], nl);
      for (int i = 0; i < n; ++i)
        for (int j = nj; j < nl; ++j) tr[s][index_t(i) * nl + j] = T(0);
    }
    adi_lanes(n, nl, cf, tr[0], tr + 1, nl, scratch, false);
    for (int s = 0; s < 3; ++s) transpose_out(n, nj, tr[s + 1], nl, z, out[s] + sy * j0, sy);
  }
}

// Same contract as ref::adi_sweep. Lanes run over contiguous x for the y- and z-sweeps (over
// rows of a transposed plane for the x-sweep); with an unpadded row shorter than the lanes the
// last n mod width lines go through ref::adi_line.
template <class T>
void adi_sweep(int axis, const adi_coeffs<T>& cf, const T* conv, const vec_view<T>& u, T* scratch,
               int o0 = 0, int o1 = -1) {
  const grid_shape& g = u.g;
  const int n = g.n;
  if (o1 < 0) o1 = n;
  constexpr int W = width<T>;
  const int round = (n + W - 1) / W * W, nl = round <= g.sy ? round : n / W * W;
  for (int o = o0; o < o1; ++o) {
    if (axis == 0) {
      const index_t b = g.at(0, 0, o);
      T* d[3] = {u.c[0] + b, u.c[1] + b, u.c[2] + b};
      const T* in[3] = {d[0], d[1], d[2]};
      adi_plane_x(cf, n, g.sy, conv + b, in, d, scratch);
      continue;
    }
    const index_t base = axis == 1 ? g.at(0, 0, o) : g.at(0, o, 0), st = axis == 1 ? g.sy : g.sz;
    T* d[3] = {u.c[0] + base, u.c[1] + base, u.c[2] + base};
    if (nl > 0) adi_lanes(n, nl, cf, conv + base, d, st, scratch, true, axis == 2);
    for (int p = nl; p < n; ++p) ref::adi_line(axis, cf, conv, u, o, p, scratch);
  }
}

}  // namespace simd
}  // namespace ff
