// The z-systems of the Poisson problem (53) one spectrum plane at a time, for a streamed pass:
// the planes of a sub-lattice eliminated from the top down on the way back (the factor of each
// mode recomputed as it goes), x_0 after the last, then the back substitution on the way up
// from the tables mi, z (zsystem). Element by element the arithmetic of simd::zsolve: the same
// results. A plane's reals: rows ky of 2 nxc reals (re, im of mode kx at 2 kx, 2 kx + 1).
#pragma once
#include <array>

#include "kernels/poisson.hpp"

namespace ff {

// One sub-lattice's elimination state, rows of modes: 1 / pivot and the multiplier of the
// current e; and the forward sums y_1 of each real, rows of 2 nxc.
template <class T>
struct zsolve_state {
  aligned_vector<T> mi, P, sy;
  explicit zsolve_state(const zsystem<T>& zs)
      : mi(size_t(zs.n) * zs.ld), P(mi.size()), sy(size_t(zs.n) * 2 * zs.nxc) {}
};

// The null modes' reals of a plane (rows 0 and n/2, modes 0 and n/2): 8 lanes.
template <class T>
std::array<index_t, 8> null_lanes(const zsystem<T>& zs) {
  const index_t r = 2 * index_t(zs.nxc) * (zs.n / 2), n = zs.n;
  return {0, 1, n, n + 1, r, r + 1, r + n, r + n + 1};
}

// The tables of the back substitution, plane e by plane e: put(e, mi, z) gets rows of modes (n x
// ld) of 1 / pivot and, second time round, of the back-substituted z; get(e) returns the planes
// put. The arithmetic of zfactor_row (forward per mode, then z back from e = M - 2), vectorized
// over the modes of a plane; zs.zi and the null modes' entries (zs.null_mi, zs.null_z) are
// filled too. Memory: a few planes, whatever M.
template <class T, class Put, class Get>
void zsolve_tables(zsystem<T>& zs, Put&& put, Get&& get) {
  using V = simd::vec<T>;
  constexpr int W = simd::width<T>;
  const int M = zs.M;
  const size_t N = size_t(zs.n) * zs.ld;
  aligned_vector<T> mv(N), pv(N), zv(N), sz(N), mi(N), z(N);
  const V one(T(1)), zero(T(0));
  for (int e = 1; e < M; ++e) {  // forward: mi_e and z'_e (put), z_1 summed
    for (size_t q = 0; q < N; q += W) {
      const V bv = simd::load_a(zs.b.data() + q), m0 = simd::load_a(mv.data() + q);
      const V mn = one / (e == 1 ? bv : bv - m0);
      const V zn = e == 1 ? -mn : ((e == M - 1 ? -one : zero) - simd::load_a(zv.data() + q)) * mn;
      const V p = e == 1 ? one : -(simd::load_a(pv.data() + q) * m0);
      simd::store_a(sz.data() + q, (e == 1 ? zero : simd::load_a(sz.data() + q)) + p * zn);
      simd::store_a(pv.data() + q, p), simd::store_a(mv.data() + q, mn),
          simd::store_a(zv.data() + q, zn);
    }
    put(e, mv.data(), zv.data());
  }
  for (size_t q = 0; q < N; q += W)
    simd::store_a(zs.zi.data() + q,
                  one / (simd::load_a(zs.b.data() + q) + simd::load_a(zv.data() + q) +
                         simd::load_a(sz.data() + q)));
  for (int ky = 0; ky < zs.n; ++ky)
    if (zs.null_row(ky)) zs.zi[size_t(ky) * zs.ld] = zs.zi[size_t(ky) * zs.ld + zs.n / 2] = T(0);
  zs.null_mi.assign(size_t(M) * 4, T(0)), zs.null_z = zs.null_mi;
  auto keep = [&](int e, const T* m, const T* zz) {
    const size_t at[4] = {0, size_t(zs.n / 2), size_t(zs.n / 2) * zs.ld,
                          size_t(zs.n / 2) * zs.ld + zs.n / 2};
    for (int i = 0; i < 4; ++i) zs.null_mi[e * 4 + i] = m[at[i]], zs.null_z[e * 4 + i] = zz[at[i]];
  };
  keep(M - 1, mv.data(), zv.data());
  for (int e = M - 2; e >= 1; --e) {  // z back substituted: z_e = z'_e - mi_e z_{e+1}
    const T *m = get(e, 0), *zf = get(e, 1);
    for (size_t q = 0; q < N; q += W)
      simd::store_a(zv.data() + q,
                    simd::load_a(zf + q) - simd::load_a(m + q) * simd::load_a(zv.data() + q));
    std::copy(m, m + N, mi.data());
    put(e, mi.data(), zv.data());
    keep(e, mi.data(), zv.data());
  }
}

namespace ref {

// The same contracts as the simd:: kernels below, mode by mode in scalars.
template <class T>
void zsolve_down(const zsystem<T>& zs, int e, T* r, const T* gprev, zsolve_state<T>& st) {
  const int L = 2 * zs.nxc;
  for (int ky = 0; ky < zs.n; ++ky)
    for (int kx = 0; kx < zs.nxc; ++kx) {
      const size_t m = size_t(ky) * zs.ld + kx;
      if (e >= 1) {  // the factor of row e, as periodic_tridiag_factor_x0first makes it
        st.P[m] = e == 1 ? T(1) : -(st.P[m] * st.mi[m]);
        st.mi[m] = T(1) / (e == 1 ? zs.b[m] : zs.b[m] - st.mi[m]);
      }
      for (int c = 0; c < 2; ++c) {
        const index_t q = index_t(ky) * L + 2 * kx + c;
        const T x = r[q] * zs.scale;
        if (e == 0) {
          r[q] = x;
          continue;
        }
        const T g = e == 1 ? x * st.mi[m] : (x - gprev[q]) * st.mi[m];
        r[q] = g;
        st.sy[q] = (e == 1 ? T(0) : st.sy[q]) + st.P[m] * g;
      }
    }
}

template <class T>
void zsolve_x0(const zsystem<T>& zs, const T* r0, const T* g1, const zsolve_state<T>& st, T* x0) {
  const int L = 2 * zs.nxc;
  for (int ky = 0; ky < zs.n; ++ky)
    for (int l = 0; l < L; ++l) {
      const index_t q = index_t(ky) * L + l;
      x0[q] = (r0[q] - g1[q] - st.sy[q]) * zs.zi[size_t(ky) * zs.ld + l / 2];
    }
}

template <class T>
void zsolve_up(const zsystem<T>& zs, int e, T* g, T* y, const T* x0, const T* mi, const T* z) {
  const int L = 2 * zs.nxc;
  for (int ky = 0; ky < zs.n; ++ky)
    for (int l = 0; l < L; ++l) {
      const index_t q = index_t(ky) * L + l;
      const size_t t = size_t(ky) * zs.ld + l / 2;
      y[q] = e == zs.M - 1 ? g[q] : g[q] - mi[t] * y[q];
      g[q] = y[q] + x0[q] * z[t];
    }
}

}  // namespace ref

namespace simd {

// fn(row start of ky in a plane's reals, row of modes ky, lane l, V) over every real of a plane.
template <class T, class F>
FF_INLINE inline void plane_lanes(const zsystem<T>& zs, F&& fn) {
  const int L = 2 * zs.nxc;
  for (int ky = 0; ky < zs.n; ++ky)
    row_lanes<T>(
        L, [&](int l, auto V) FF_INLINE { fn(index_t(ky) * L + l, size_t(ky) * zs.ld, l, V); });
}

// Plane m of a sub-lattice on the way down, e = M - m (e = 0: m = 0, only scaled): r (in the
// plane's transform, out its eliminated values g), gprev the plane above's g (e >= 2).
template <class T>
void zsolve_down(const zsystem<T>& zs, int e, T* r, const T* gprev, zsolve_state<T>& st) {
  constexpr int W = width<T>;
  if (e == 0) {
    plane_lanes(zs, [&](index_t q, size_t, int, auto V) FF_INLINE {
      lane_store(r + q, lane_load(r + q, V) * decltype(V)(zs.scale));
    });
    return;
  }
  const vec<T> one(T(1));
  for (int ky = 0; ky < zs.n; ++ky)  // the factor of row e, as zfactor_row makes it
    for (int k = 0; k < zs.ld; k += W) {
      const size_t q = size_t(ky) * zs.ld + k;
      const vec<T> bv = load_a(zs.b.data() + q), mv = load_a(st.mi.data() + q);
      store_a(st.P.data() + q, e == 1 ? one : -(load_a(st.P.data() + q) * mv));
      store_a(st.mi.data() + q, one / (e == 1 ? bv : bv - mv));
    }
  plane_lanes(zs, [&](index_t q, size_t row, int l, auto V) FF_INLINE {
    using VT = decltype(V);
    const VT x = lane_load(r + q, V) * VT(zs.scale), mi = lane_table(st.mi.data() + row, l, V);
    const VT g = e == 1 ? x * mi : (x - lane_load(gprev + q, V)) * mi;
    lane_store(r + q, g);
    lane_store(st.sy.data() + q, (e == 1 ? VT(T(0)) : lane_load(st.sy.data() + q, V)) +
                                     lane_table(st.P.data() + row, l, V) * g);
  });
}

// x_0 of every real into x0, from plane m = 0's scaled transform r0 and plane m = 1's g.
template <class T>
void zsolve_x0(const zsystem<T>& zs, const T* r0, const T* g1, const zsolve_state<T>& st, T* x0) {
  plane_lanes(zs, [&](index_t q, size_t row, int l, auto V) FF_INLINE {
    lane_store(x0 + q,
               (lane_load(r0 + q, V) - lane_load(g1 + q, V) - lane_load(st.sy.data() + q, V)) *
                   lane_table(zs.zi.data() + row, l, V));
  });
}

// Plane m >= 1 on the way up, e = M - m: g (in) becomes the solution x = y + x0 z; y holds y_{e+1}
// (the plane below's, unused for e = M - 1) and becomes y_e. mi, z: the tables' plane e.
template <class T>
void zsolve_up(const zsystem<T>& zs, int e, T* g, T* y, const T* x0, const T* mi, const T* z) {
  plane_lanes(zs, [&](index_t q, size_t row, int l, auto V) FF_INLINE {
    using VT = decltype(V);
    const VT gv = lane_load(g + q, V);
    const VT yv = e == zs.M - 1 ? gv : gv - lane_table(mi + row, l, V) * lane_load(y + q, V);
    lane_store(y + q, yv);
    lane_store(g + q, yv + lane_load(x0 + q, V) * lane_table(z + row, l, V));
  });
}

}  // namespace simd

// The null modes' solutions of one sub-lattice, gauged: per plane m their 8 reals, from the
// forward values the way down kept (down[m], m >= 1: g; m = 0: the scaled transform) and the
// sums y_1; the arithmetic of simd::zsolve's scalar lanes, then its zero mean. The tables'
// entries of the null modes are zs.null_mi, zs.null_z (zsolve_tables).
template <class T>
void zsolve_null(const zsystem<T>& zs, std::vector<std::array<T, 8>>& down,
                 const zsolve_state<T>& st) {
  const int M = zs.M;
  const auto lanes = null_lanes(zs);
  for (int i = 0; i < 8; ++i) {
    const index_t q = lanes[i];
    const size_t row = (i < 4 ? 0 : size_t(zs.n / 2)) * zs.ld;
    const int kx = int(q % (2 * zs.nxc)) / 2, mode = i / 2;  // the mode's place in null_mi
    const T x0 = (down[0][i] - down[1][i] - st.sy[q]) * zs.zi[row + kx];
    T y = 0;
    for (int e = M - 1; e >= 1; --e) {
      const int m = M - e;
      y = e == M - 1 ? down[m][i] : down[m][i] - zs.null_mi[e * 4 + mode] * y;
      down[m][i] = y + x0 * zs.null_z[e * 4 + mode];
    }
    down[0][i] = x0;
    T mean = 0;
    for (int m = 0; m < M; ++m) mean += down[m][i] / T(M);
    for (int m = 0; m < M; ++m) down[m][i] -= mean;
  }
}

}  // namespace ff
