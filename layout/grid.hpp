// The periodic N^3 lattice: padded strides (the paper's "odd stride"), one array per component.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>

#include "layout/aligned.hpp"

namespace ff {

using index_t = std::ptrdiff_t;

// Element (i, j, k) of a lattice array sits at i + sy*j + sz*slot(k): x is contiguous. Plane k
// is held in slot wrap(k - kb) & pmask. The whole lattice: kb = 0, pmask = -1; a ring of b
// planes (b a power of two dividing n, the paper's KX = MOD b (K)): pmask = b - 1; an MPI
// rank's slab, planes [k0 - below, k1 + above) cyclically: kb = that first plane, held planes.
struct grid_shape {
  int n = 0;           // lattice points per axis
  index_t sy = 0;      // row stride (elements)
  index_t sz = 0;      // plane stride (elements)
  index_t pmask = -1;  // a ring's mask (-1: none)
  int kb = 0;          // the plane in slot 0
  int held = 0;        // planes held without a ring (0: all n)
  index_t plane_slot(int k) const {
    const int s = k - kb;
    return (s < 0 ? s + n : s) & pmask;
  }
  index_t at(int i, int j, int k) const { return i + sy * j + sz * plane_slot(k); }
  index_t slot(int k) const { return sz * plane_slot(k); }  // the offset of plane k
  index_t planes() const { return pmask >= 0 ? pmask + 1 : held > 0 ? held : n; }
  index_t size() const { return sz * planes(); }  // elements of one lattice array
  bool whole() const { return planes() == n; }
};

// The shape of g held as a ring of b planes (b = n: the whole lattice, b = 1: one plane).
inline grid_shape ring_shape(grid_shape g, int b) {
  g.pmask = b >= g.n ? -1 : b - 1;
  return g;
}

// The shape of g held as planes [k0 - below, k1 + above) (cyclic): a z-slab and its ghost
// planes. The whole lattice when that is every plane.
inline grid_shape slab_shape(grid_shape g, int k0, int k1, int below, int above) {
  const int held = k1 - k0 + below + above;
  g.pmask = -1;
  if (held >= g.n) return g.kb = 0, g.held = 0, g;
  g.kb = ((k0 - below) % g.n + g.n) % g.n, g.held = held;
  return g;
}

inline bool is_pow2(index_t v) { return v > 0 && (v & (v - 1)) == 0; }

// A stride is "bad" when it is a power of two or a multiple of 4 KiB: rows or planes then map
// onto the same cache sets (the modern face of the Cray's memory-bank conflicts).
inline bool bad_stride(index_t elems, std::size_t elem_bytes) {
  return is_pow2(elems) || (elems * static_cast<index_t>(elem_bytes)) % 4096 == 0;
}

// Rows start on cache lines (so SIMD loads along x are aligned); padded strides avoid bad ones.
template <class T>
grid_shape make_shape(int n, bool padded = true) {
  grid_shape g;
  g.n = n;
  if (!padded) {
    g.sy = n;
    g.sz = index_t(n) * n;
    return g;
  }
  const index_t line = cache_line / sizeof(T);
  g.sy = (n + line - 1) / line * line;
  while (bad_stride(g.sy, sizeof(T))) g.sy += line;
  g.sz = (g.sy * n + line - 1) / line * line;
  while (bad_stride(g.sz, sizeof(T))) g.sz += line;
  return g;
}

inline int wrap(int i, int n) {
  int r = i % n;
  return r < 0 ? r + n : r;
}

// A velocity-like field: three separate aligned arrays (structure of arrays).
template <class T>
struct vec_field {
  grid_shape g;
  std::array<aligned_vector<T>, 3> c;
  vec_field() = default;
  explicit vec_field(const grid_shape& shape) : g(shape) {
    for (auto& a : c) a.assign(g.size(), T(0));
  }
  T* operator[](int s) { return c[s].data(); }
  const T* operator[](int s) const { return c[s].data(); }
};

// A scalar lattice function (pressure, divergence).
template <class T>
struct scalar_field {
  grid_shape g;
  aligned_vector<T> v;
  scalar_field() = default;
  explicit scalar_field(const grid_shape& shape) : g(shape), v(shape.size(), T(0)) {}
  T* data() { return v.data(); }
  const T* data() const { return v.data(); }
};

// Views handed to kernels: three component pointers over one shape.
template <class T>
struct vec_view {
  grid_shape g;
  std::array<T*, 3> c;
};

template <class T>
vec_view<T> view(vec_field<T>& f) {
  return {f.g, {f[0], f[1], f[2]}};
}
template <class T>
vec_view<const T> view(const vec_field<T>& f) {
  return {f.g, {f[0], f[1], f[2]}};
}

}  // namespace ff
