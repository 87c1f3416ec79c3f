// The projection's Poisson problem (53), D.G p = rhs, by the Fourier-Toeplitz method: 2D FFT of
// every z-plane, then for each Fourier mode (kx, ky) a z-problem coupling z and z +- 2h that
// splits into two periodic tridiagonal systems (even and odd planes), then the inverse FFT.
// The z-systems are eliminated from the top plane down and x_0 found from the forward sums
// (ref::periodic_tridiag_*_x0first), the order a streamed pass meets the planes in; their
// factors depend on the mode alone and are made once (zsystem).
#pragma once
#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "kernels/simd.hpp"
#include "kernels/tridiag.hpp"
#include "layout/grid.hpp"

namespace ff {

// Fourier coefficients of planes 0 <= k < planes: plane k, row ky, column kx at
// k*cplane + (ky - ky0)*nxc + kx. Every row of a plane (ky0 = 0, rows = n), or rows
// [ky0, ky0 + rows) of every plane (an MPI rank's share of the z-systems).
template <class T>
struct spectrum {
  int n = 0, nxc = 0, ky0 = 0;
  index_t cplane = 0;
  aligned_vector<std::complex<T>> c;
  std::complex<T>* lent = nullptr;  // storage lent by its owner instead of c (see lend)
  explicit spectrum(int nn = 0, int planes = -1, int first_row = 0, int rows = -1)
      : n(nn), nxc(nn / 2 + 1), ky0(first_row) {
    // Planes start on cache lines; neither the plane stride nor the two-plane stride of the
    // sub-lattice z-solves may be a bad stride (a multiple of 4 KiB maps them onto one set).
    const index_t line = cache_line / sizeof(std::complex<T>);
    cplane = (index_t(rows < 0 ? n : rows) * nxc + line - 1) / line * line;
    while (bad_stride(cplane, sizeof(std::complex<T>)) ||
           bad_stride(2 * cplane, sizeof(std::complex<T>)))
      cplane += line;
    c.assign(cplane * (planes < 0 ? n : planes), std::complex<T>(0));
  }
  std::complex<T>* plane(int k) { return (lent ? lent : c.data()) + k * cplane; }
  // Storage of `capacity` reals (64-byte aligned) in place of c, if it holds c: c is freed.
  bool lend(T* storage, std::size_t capacity) {
    if (c.empty() || capacity < 2 * c.size()) return false;
    lent = reinterpret_cast<std::complex<T>*>(storage);
    aligned_vector<std::complex<T>>().swap(c);
    return true;
  }
  T* reals(int k) { return reinterpret_cast<T*>(plane(k)); }
};

// sigma(kx, ky) = sin^2(2 pi kx / n) + sin^2(2 pi ky / n): minus h^2 times the x-y symbol of
// D.G. Exactly zero (a null mode, gauged) when kx, ky are both in {0, n/2}.
template <class T>
T xy_symbol(int kx, int ky, int n) {
  if ((kx == 0 || 2 * kx == n) && (ky == 0 || 2 * ky == n)) return T(0);
  const double sx = std::sin(2 * M_PI * kx / n), sy = std::sin(2 * M_PI * ky / n);
  return T(sx * sx + sy * sy);
}

// The z-problem of mode (kx, ky) on a sub-lattice of M = n/2 planes k = 2m + parity:
// p_{m+1} + p_{m-1} + b p_m = r_m, b = -(2 + 4 sigma), r = 4 h^2 rhs / n^2 (with the inverse
// FFT's 1/n^2). Unknown e = 0 is plane m = 0, e = 1 .. M-1 are m = M - e: eliminated from the
// top plane down. Per mode and e the factor of periodic_tridiag_factor_x0first (a = c = 1): 1 /
// pivot mi (= cp), the multiplier P of the forward sums, the correction z; zi the inverse pivot
// of the x_0 equation (0 for a null mode, whose solution then gets zero mean). The factor
// depends on the mode alone: a streamed pass, which eliminates in one pass and substitutes back
// in the next, keeps mi, z and zi as tables (kernels/zsolve_planes.hpp fills them).
template <class T>
struct zsystem {
  int n, M, nxc, ld;        // ld: modes per table row, padded to whole vectors
  T scale;                  // 4 h^2 / n^2
  aligned_vector<T> b;      // at ky * ld + kx (padding modes: a harmless -6)
  aligned_vector<T> mi, z;  // tables at (e * n + ky) * ld + kx, 1 <= e < M: a plane e's together
  aligned_vector<T> zi;     // table at ky * ld + kx
  aligned_vector<T> null_mi, null_z;  // the tables at the null modes (0, 0), (n/2, 0), (0, n/2),
                                      // (n/2, n/2): at e * 4 + mode
  zsystem(int nn, T h) : n(nn), M(nn / 2), nxc(nn / 2 + 1) {
    ld = (nxc + simd::width<T> - 1) / simd::width<T> * simd::width<T>;
    scale = T(4) * h * h / (T(n) * T(n));
    b.assign(size_t(n) * ld, T(-6));
    for (int ky = 0; ky < n; ++ky)
      for (int kx = 0; kx < nxc; ++kx)
        b[size_t(ky) * ld + kx] = -(T(2) + T(4) * xy_symbol<T>(kx, ky, n));
    zi.assign(size_t(n) * ld, T(0));
  }
  size_t at(int e, int ky) const { return (size_t(e) * n + ky) * ld; }
  bool null_row(int ky) const { return ky == 0 || 2 * ky == n; }
  bool null_mode(int kx, int ky) const { return null_row(ky) && (kx == 0 || 2 * kx == n); }
};

namespace ref {

// The z-problem of mode (kx, ky) on sub-lattice `parity`, in place, with its factor from
// periodic_tridiag_factor_x0first. The null modes get zero mean (summed in plane order).
// scratch: 6 M values.
template <class T>
void zsolve_mode(spectrum<T>& sp, const zsystem<T>& zs, int kx, int ky, int parity, T* scratch) {
  const int M = zs.M;
  T *a = scratch, *bb = a + M, *work = bb + M, *mi = work, *z = work + 2 * M, *P = work + 3 * M;
  for (int m = 0; m < M; ++m) a[m] = T(1), bb[m] = zs.b[size_t(ky) * zs.ld + kx];
  periodic_tridiag_factor_x0first(M, a, bb, a, work, zs.null_mode(kx, ky));
  const index_t col = index_t(ky - sp.ky0) * sp.nxc + kx;
  auto p = [&](int m) -> std::complex<T>& { return sp.plane(2 * m + parity)[col]; };
  for (int m = 0; m < M; ++m) p(m) *= zs.scale;
  std::complex<T> sy(0), g(0);
  for (int e = 1; e < M; ++e) {  // forward: planes m = M - e, from the top down
    g = e == 1 ? p(M - e) * mi[e] : (p(M - e) - g) * mi[e];
    p(M - e) = g;
    sy = sy + P[e] * g;
  }
  const std::complex<T> x0 = (p(0) - g - sy) * z[0];
  std::complex<T> y = g;  // y_{M-1} = g_{M-1}, at m = 1
  for (int e = M - 1; e >= 1; --e) {
    if (e < M - 1) y = p(M - e) - mi[e] * y;
    p(M - e) = y + x0 * z[e];
  }
  p(0) = x0;
  if (zs.null_mode(kx, ky)) {  // gauge: zero mean on the sub-lattice
    std::complex<T> mean(0);
    for (int m = 0; m < M; ++m) mean += p(m) / T(M);
    for (int m = 0; m < M; ++m) p(m) -= mean;
  }
}

// z-solves of the modes with ky0 <= ky < ky1 (rows of the spectrum), both sub-lattices.
template <class T>
void zsolve(spectrum<T>& sp, const zsystem<T>& zs, T* scratch, int ky0 = 0, int ky1 = -1) {
  if (ky1 < 0) ky1 = sp.n;
  for (int ky = ky0; ky < ky1; ++ky)
    for (int kx = 0; kx < sp.nxc; ++kx)
      for (int parity = 0; parity < 2; ++parity) zsolve_mode(sp, zs, kx, ky, parity, scratch);
}

}  // namespace ref

namespace simd {

// The factor of one row of modes (M planes of ld modes: mi, P, z at e * ld + kx, zi at kx) and
// the forward sums y_1 of its reals; and ref::zsolve_mode's 6 M.
template <class T>
index_t zsolve_scratch_size(int n) {
  const zsystem<T> zs(n, T(1));
  const index_t lanes = (2 * (n / 2 + 1) + width<T> - 1) / width<T> * width<T>;
  return std::max<index_t>(3 * index_t(zs.M) * zs.ld + zs.ld + lanes, 6 * zs.M);
}

// The factor of row ky's modes, vectorized over the modes (e outermost): element by element the
// arithmetic of ref::periodic_tridiag_factor_x0first with a = c = 1. Rows of ld: mi, P, z at
// e * ld + kx (1 <= e < M), zi at kx.
template <class T>
void zfactor_row(const zsystem<T>& zs, int ky, T* mi, T* P, T* z, T* zi) {
  constexpr int W = width<T>;
  const int M = zs.M, ld = zs.ld;
  const T* b = zs.b.data() + size_t(ky) * ld;
  const auto one = vec<T>(T(1)), zero = vec<T>(T(0));
  for (int k = 0; k < ld; k += W) {
    const vec<T> bv = load_a(b + k);
    vec<T> mv = one, pv = one, zv = zero, sz = zero;
    for (int e = 1; e < M; ++e) {
      const vec<T> mn = one / (e == 1 ? bv : bv - mv);
      const vec<T> zn = e == 1 ? -mn : ((e == M - 1 ? -one : zero) - zv) * mn;
      pv = e == 1 ? one : -(pv * mv);
      sz = sz + pv * zn;
      mv = mn, zv = zn;
      store_a(mi + e * ld + k, mn), store_a(P + e * ld + k, pv), store_a(z + e * ld + k, zn);
    }
    store_a(zi + k, one / (bv + zv + sz));
  }
  if (zs.null_row(ky)) zi[0] = T(0), zi[zs.n / 2] = T(0);
  for (int e = M - 2; e >= 1; --e)
    for (int k = 0; k < ld; k += W) {
      T* q = z + e * ld + k;
      store_a(q, load_a(q) - load_a(mi + e * ld + k) * load_a(q + ld));
    }
}

// The reals l0 <= l < l1 of one row (mode l / 2), vectors first: fn(l, V) with V = vec<T> or T
// (the tail), and the table value of each lane by tab(v, l).
template <class T, class F>
FF_INLINE inline void row_lanes(int L, F&& fn) {
  constexpr int W = width<T>;
  const int full = L / W * W;
  for (int l = 0; l < full; l += W) fn(l, vec<T>());
  for (int l = full; l < L; ++l) fn(l, T());
}
template <class T>
vec<T> lane_table(const T* row, int l, vec<T>) {
  return load_twice(row + l / 2);
}
template <class T>
T lane_table(const T* row, int l, T) {
  return row[l / 2];
}
template <class V, class T>
V lane_load(const T* p, V) {
  if constexpr (std::is_same_v<V, T>)
    return *p;
  else
    return load(p);
}
template <class V, class T>
void lane_store(T* p, const V& v) {
  if constexpr (std::is_same_v<V, T>)
    *p = v;
  else
    store(p, v);
}

// Same contract as ref::zsolve. Lanes run over the reals of a row ky (all kx at once), the
// recurrence over the planes of a sub-lattice, the paper's vector loop (planes outer, lanes
// inner); the lanes past the last full vector take the same arithmetic in scalars. scratch:
// zsolve_scratch_size<T>(n) reals (the forward sums), 64-byte aligned.
template <class T>
void zsolve(spectrum<T>& sp, const zsystem<T>& zs, T* scratch, int ky0 = 0, int ky1 = -1) {
  const int n = sp.n, M = n / 2, L = 2 * sp.nxc;
  if (ky1 < 0) ky1 = n;
  const index_t ds = 4 * sp.cplane;  // two planes of reals
  const int ld = zs.ld;
  T *fmi = scratch, *fP = fmi + M * ld, *fz = fP + M * ld, *zi = fz + M * ld, *sy = zi + ld;
  for (int ky = ky0; ky < ky1; ++ky) {
    zfactor_row(zs, ky, fmi, fP, fz, zi);
    for (int parity = 0; parity < 2; ++parity) {
      T* d = sp.reals(parity) + 2 * index_t(ky - sp.ky0) * sp.nxc;
      auto each = [&](auto&& fn) { row_lanes<T>(L, fn); };
      for (int m = 0; m < M; ++m)
        each([&](int l, auto V) FF_INLINE {
          lane_store(d + m * ds + l, lane_load(d + m * ds + l, V) * decltype(V)(zs.scale));
        });
      for (int e = 1; e < M; ++e) {  // forward: planes m = M - e, from the top down
        const T *mi = fmi + e * ld, *P = fP + e * ld;
        T* r = d + (M - e) * ds;
        each([&](int l, auto V) FF_INLINE {
          using VT = decltype(V);
          const VT g =
              e == 1 ? lane_load(r + l, V) * lane_table(mi, l, V)
                     : (lane_load(r + l, V) - lane_load(r + ds + l, V)) * lane_table(mi, l, V);
          lane_store(r + l, g);
          lane_store(sy + l, (e == 1 ? VT(T(0)) : lane_load(sy + l, V)) + lane_table(P, l, V) * g);
        });
      }
      each([&](int l, auto V) FF_INLINE {  // x_0, then y back up from plane m = 2
        lane_store(d + l, (lane_load(d + l, V) - lane_load(d + ds + l, V) - lane_load(sy + l, V)) *
                              lane_table(zi, l, V));
      });
      for (int e = M - 2; e >= 1; --e) {
        const T* mi = fmi + e * ld;
        T* y = d + (M - e) * ds;
        each([&](int l, auto V) FF_INLINE {
          lane_store(y + l, lane_load(y + l, V) - lane_table(mi, l, V) * lane_load(y - ds + l, V));
        });
      }
      for (int e = M - 1; e >= 1; --e) {  // x = y + x_0 z
        const T* z = fz + e * ld;
        T* x = d + (M - e) * ds;
        each([&](int l, auto V) FF_INLINE {
          lane_store(x + l, lane_load(x + l, V) + lane_load(d + l, V) * lane_table(z, l, V));
        });
      }
      if (!zs.null_row(ky)) continue;
      for (int l : {0, 1, n, n + 1}) {  // the null modes kx = 0, n/2: zero mean
        T mean = 0;
        for (int m = 0; m < M; ++m) mean += d[m * ds + l] / T(M);
        for (int m = 0; m < M; ++m) d[m * ds + l] -= mean;
      }
    }
  }
}

}  // namespace simd
}  // namespace ff
