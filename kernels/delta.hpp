// Regularized delta functions (39)-(40) and the 4x4x4 stencil of a fiber point.
#pragma once
#include <cmath>

#include "layout/grid.hpp"

namespace ff {

enum class kernel_kind { cosine, peskin4 };

namespace ref {

// (40): phi(r) = (1 + cos(pi r / 2)) / 4 for |r| < 2, delta_h(x) = phi(x / h) / h.
template <class T>
T phi_cosine(T r) {
  const T a = std::abs(r);
  return a < T(2) ? (T(1) + std::cos(T(M_PI) * a / T(2))) / T(4) : T(0);
}

// Peskin's standard 4-point kernel (Acta Numerica 2002): also has zero first moment.
template <class T>
T phi_peskin4(T r) {
  const T a = std::abs(r);
  if (a < T(1)) return (T(3) - T(2) * a + std::sqrt(T(1) + T(4) * a - T(4) * a * a)) / T(8);
  if (a < T(2)) return (T(5) - T(2) * a - std::sqrt(T(-7) + T(12) * a - T(4) * a * a)) / T(8);
  return T(0);
}

template <class T>
T phi(kernel_kind kind, T r) {
  return kind == kernel_kind::cosine ? phi_cosine(r) : phi_peskin4(r);
}

// One axis of the stencil: s = X/h in lattice units; nodes i0 .. i0+3 (unwrapped) get the
// weights w[j] = phi(s - (i0 + j)). Returns i0 = floor(s) - 1.
template <class T>
int axis_weights(kernel_kind kind, T s, T w[4]) {
  const T fl = std::floor(s);
  const T f = s - fl;
  for (int j = 0; j < 4; ++j) w[j] = phi(kind, f + T(1) - T(j));
  return static_cast<int>(fl) - 1;
}

// The 4x4x4 box of a point: wrapped node indices per axis and the 1D weights (39).
template <class T>
struct stencil {
  int i[4], j[4], k[4];
  T wx[4], wy[4], wz[4];
};

template <class T>
void point_stencil(kernel_kind kind, T x, T y, T z, T h, int n, stencil<T>& st) {
  const int i0 = axis_weights(kind, x / h, st.wx);
  const int j0 = axis_weights(kind, y / h, st.wy);
  const int k0 = axis_weights(kind, z / h, st.wz);
  for (int a = 0; a < 4; ++a) {
    st.i[a] = wrap(i0 + a, n);
    st.j[a] = wrap(j0 + a, n);
    st.k[a] = wrap(k0 + a, n);
  }
}

// Calls fn(w, q) for the 64 nodes q of the box with weight w = phi phi phi (39), skipping the
// nodes outside lattice planes k0 <= k < k1.
template <class T, class F>
void for_box(const stencil<T>& st, const grid_shape& g, int k0, int k1, F&& fn) {
  for (int c = 0; c < 4; ++c) {
    if (st.k[c] < k0 || st.k[c] >= k1) continue;
    for (int b = 0; b < 4; ++b)
      for (int a = 0; a < 4; ++a)
        fn(st.wx[a] * st.wy[b] * st.wz[c], g.at(st.i[a], st.j[b], st.k[c]));
  }
}

// Plane index K of a point: it lies on or above plane K and below plane K+1.
template <class T>
int plane_index(T z, T h, int n) {
  return wrap(static_cast<int>(std::floor(z / h)), n);
}

}  // namespace ref
}  // namespace ff
