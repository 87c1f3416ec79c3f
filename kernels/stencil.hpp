// Central differences (29), (32)-(33): the divergence D.u and the gradient G p of the projection.
#pragma once
#include "kernels/simd.hpp"
#include "layout/grid.hpp"

namespace ff::ref {

// fn(i, j, k) over the nodes of planes k0 <= k < k1 (k1 < 0: the last plane).
template <class F>
void for_planes(const grid_shape& g, int k0, int k1, F&& fn) {
  if (k1 < 0) k1 = g.n;
  for (int k = k0; k < k1; ++k)
    for (int j = 0; j < g.n; ++j)
      for (int i = 0; i < g.n; ++i) fn(i, j, k);
}

// out = scale * D.u on planes k0 <= k < k1, D.u = sum_s (u_s(x + h e_s) - u_s(x - h e_s)) / 2h
template <class T>
void divergence(const vec_view<const T>& u, T h, T scale, T* out, int k0 = 0, int k1 = -1) {
  const grid_shape& g = u.g;
  const int n = g.n;
  const T c = scale / (T(2) * h);
  for_planes(g, k0, k1, [&](int i, int j, int k) {
    const T dx = u.c[0][g.at(wrap(i + 1, n), j, k)] - u.c[0][g.at(wrap(i - 1, n), j, k)];
    const T dy = u.c[1][g.at(i, wrap(j + 1, n), k)] - u.c[1][g.at(i, wrap(j - 1, n), k)];
    const T dz = u.c[2][g.at(i, j, wrap(k + 1, n))] - u.c[2][g.at(i, j, wrap(k - 1, n))];
    out[g.at(i, j, k)] = c * (dx + dy + dz);
  });
}

// (51): u_s -= scale * D0_s p on planes k0 <= k < k1 (scale = dt / rho). pg: p's shape when it is
// not u's (a ring of planes).
template <class T>
void grad_correct(const T* p, T h, T scale, const vec_view<T>& u, int k0 = 0, int k1 = -1,
                  const grid_shape* pg = nullptr) {
  const grid_shape& g = u.g;
  const grid_shape& G = pg ? *pg : g;
  const int n = g.n;
  const T c = scale / (T(2) * h);
  for_planes(g, k0, k1, [&](int i, int j, int k) {
    const index_t q = g.at(i, j, k);
    u.c[0][q] -= c * (p[G.at(wrap(i + 1, n), j, k)] - p[G.at(wrap(i - 1, n), j, k)]);
    u.c[1][q] -= c * (p[G.at(i, wrap(j + 1, n), k)] - p[G.at(i, wrap(j - 1, n), k)]);
    u.c[2][q] -= c * (p[G.at(i, j, wrap(k + 1, n))] - p[G.at(i, j, wrap(k - 1, n))]);
  });
}

}  // namespace ff::ref

namespace ff::simd {

// Rows of a plane range: fn(j, k, jm, jp, km, kp) with the wrapped neighbour rows and planes.
template <class F>
void for_rows(const grid_shape& g, int k0, int k1, F&& fn) {
  if (k1 < 0) k1 = g.n;
  for (int k = k0; k < k1; ++k)
    for (int j = 0; j < g.n; ++j)
      fn(g.at(0, j, k), g.at(0, wrap(j - 1, g.n), k), g.at(0, wrap(j + 1, g.n), k),
         g.at(0, j, wrap(k - 1, g.n)), g.at(0, j, wrap(k + 1, g.n)));
}

// Interior of a row vectorized along x: i = 1 .. 1 + W floor((n-2)/W); the ends use the wrap.
inline int simd_end(int n, int W) { return 1 + (n - 2) / W * W; }

// Same contract as ref::divergence.
template <class T>
void divergence(const vec_view<const T>& u, T h, T scale, T* out, int k0 = 0, int k1 = -1) {
  const grid_shape& g = u.g;
  const int n = g.n, W = width<T>, e = simd_end(n, W);
  const T c = scale / (T(2) * h);
  for_rows(g, k0, k1, [&](index_t r, index_t jm, index_t jp, index_t km, index_t kp) {
    const T *ux = u.c[0] + r, *uy = u.c[1], *uz = u.c[2];
    auto node = [&](int i) {
      const T dx = ux[wrap(i + 1, n)] - ux[wrap(i - 1, n)];
      out[r + i] = c * (dx + (uy[jp + i] - uy[jm + i]) + (uz[kp + i] - uz[km + i]));
    };
    node(0);
    for (int i = 1; i < e; i += W) {
      const vec<T> d = (load(ux + i + 1) - load(ux + i - 1)) +
                       (load(uy + jp + i) - load(uy + jm + i)) +
                       (load(uz + kp + i) - load(uz + km + i));
      store(out + r + i, vec<T>(c) * d);
    }
    for (int i = e; i < n; ++i) node(i);
  });
}

// Same contract as ref::grad_correct.
template <class T>
void grad_correct(const T* p, T h, T scale, const vec_view<T>& u, int k0 = 0, int k1 = -1,
                  const grid_shape* pg = nullptr) {
  const grid_shape& g = u.g;
  const grid_shape& G = pg ? *pg : g;
  const int n = g.n, W = width<T>, e = simd_end(n, W);
  if (k1 < 0) k1 = n;
  const T c = scale / (T(2) * h);
  const vec<T> cv(c);
  for (int k = k0; k < k1; ++k)
    for (int j = 0; j < n; ++j) {
      const index_t ru = g.at(0, j, k), jm = G.at(0, wrap(j - 1, n), k);
      const index_t jp = G.at(0, wrap(j + 1, n), k), km = G.at(0, j, wrap(k - 1, n));
      const index_t kp = G.at(0, j, wrap(k + 1, n));
      T *ux = u.c[0] + ru, *uy = u.c[1] + ru, *uz = u.c[2] + ru;
      const T* pr = p + G.at(0, j, k);
      auto node = [&](int i) {
        ux[i] -= c * (pr[wrap(i + 1, n)] - pr[wrap(i - 1, n)]);
        uy[i] -= c * (p[jp + i] - p[jm + i]);
        uz[i] -= c * (p[kp + i] - p[km + i]);
      };
      node(0);
      for (int i = 1; i < e; i += W) {
        store(ux + i, load(ux + i) - cv * (load(pr + i + 1) - load(pr + i - 1)));
        store(uy + i, load(uy + i) - cv * (load(p + jp + i) - load(p + jm + i)));
        store(uz + i, load(uz + i) - cv * (load(p + kp + i) - load(p + km + i)));
      }
      for (int i = e; i < n; ++i) node(i);
    }
}

}  // namespace ff::simd
