// Fibers: groups stored structure-of-arrays with the fiber index innermost (SIMD lanes = fibers),
// and the flat marker list that the fluid-fiber interaction works on in batches of 64.
#pragma once
#include <vector>

#include "layout/aligned.hpp"
#include "layout/grid.hpp"

namespace ff {

constexpr int lane_pad = 16;    // fibers per group are padded to this (16 floats = 8 doubles x 2)
constexpr int batch_size = 64;  // the paper's DELTA(M, NPT) batch: 64 fiber points

// Point k of fiber l sits at k*ld + l; lanes nf <= l < ld are padding (copies of fiber nf-1).
template <class T>
struct fiber_view {
  T* x;
  T* y;
  T* z;
  int np, nf, ld;
  index_t at(int k, int l) const { return index_t(k) * ld + l; }
};

// One group of fibers: all have the same number of points np.
template <class T>
struct fiber_block {
  int nf = 0, np = 0, ld = 0;
  aligned_vector<T> x, y, z;
  fiber_block() = default;
  fiber_block(int nfibers, int npoints)
      : nf(nfibers), np(npoints), ld((nfibers + lane_pad - 1) / lane_pad * lane_pad) {
    x.assign(index_t(np) * ld, T(0));
    y.assign(index_t(np) * ld, T(0));
    z.assign(index_t(np) * ld, T(0));
  }
  fiber_view<T> view() { return {x.data(), y.data(), z.data(), np, nf, ld}; }
  fiber_view<const T> view() const { return {x.data(), y.data(), z.data(), np, nf, ld}; }
  fiber_view<const T> cview() const { return view(); }
  // Fill the padding lanes with copies of the last real fiber (finite, never used).
  void fill_padding() {
    for (int k = 0; k < np; ++k)
      for (int l = nf; l < ld; ++l) {
        index_t d = index_t(k) * ld + l, s = index_t(k) * ld + nf - 1;
        x[d] = x[s];
        y[d] = y[s];
        z[d] = z[s];
      }
  }
};

// A read-only list of points for the interaction kernels.
template <class T>
struct point_view {
  const T* x;
  const T* y;
  const T* z;
  int count;
};

// All fiber points of all groups, flat, padded to a multiple of 64 with inert points (force 0).
// `plane` keeps each point's plane index K = floor(z/h) mod N (the paper's sort key for the
// small-central-memory mode and for the colored scatter).
template <class T>
struct marker_set {
  int count = 0, padded = 0;
  aligned_vector<T> x, y, z;
  aligned_vector<T> f[3];  // force density times its quadrature weight dq ds
  aligned_vector<T> u[3];  // interpolated velocity
  std::vector<int> plane;
  void resize(int n) {
    count = n;
    padded = (n + batch_size - 1) / batch_size * batch_size;
    for (auto* a : {&x, &y, &z, &f[0], &f[1], &f[2], &u[0], &u[1], &u[2]}) a->assign(padded, T(0));
    plane.assign(padded, 0);
  }
  point_view<T> points() const { return {x.data(), y.data(), z.data(), padded}; }
};

}  // namespace ff
