// Central differences (29), (32)-(33): the divergence D.u and the gradient G p of the projection.
#pragma once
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

// (51): u_s -= scale * D0_s p on planes k0 <= k < k1 (scale = dt / rho)
template <class T>
void grad_correct(const T* p, T h, T scale, const vec_view<T>& u, int k0 = 0, int k1 = -1) {
  const grid_shape& g = u.g;
  const int n = g.n;
  const T c = scale / (T(2) * h);
  for_planes(g, k0, k1, [&](int i, int j, int k) {
    const index_t q = g.at(i, j, k);
    u.c[0][q] -= c * (p[g.at(wrap(i + 1, n), j, k)] - p[g.at(wrap(i - 1, n), j, k)]);
    u.c[1][q] -= c * (p[g.at(i, wrap(j + 1, n), k)] - p[g.at(i, wrap(j - 1, n), k)]);
    u.c[2][q] -= c * (p[g.at(i, j, wrap(k + 1, n))] - p[g.at(i, j, wrap(k - 1, n))]);
  });
}

}  // namespace ff::ref
