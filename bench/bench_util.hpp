// Shared set-up of the micro-benchmarks: the paper's torus at a given N, random lattice fields.
#pragma once
#include <algorithm>
#include <random>

#include "solver/ranks/ib_solver.hpp"

namespace ffb {

inline std::vector<ff::group_init> torus(int n) {
  ff::torus_spec t;
  t.minor_radius = std::sqrt(2.0) * t.n * t.major_radius / t.m;
  return ff::build_torus(t, n);
}

template <class T>
void fill_random(ff::vec_field<T>& u, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> d(-1, 1);
  for (auto& c : u.c)
    for (auto& v : c) v = T(d(rng));
}

// All torus points as a marker set, with random forces, in the solver's order: counting-sorted
// by lattice cell, plane then row.
template <class T>
ff::marker_set<T> torus_markers(int n) {
  ff::marker_set<T> mk;
  const auto groups = torus(n);
  std::vector<double> x, y, z;
  for (const auto& g : groups)
    x.insert(x.end(), g.x.begin(), g.x.end()), y.insert(y.end(), g.y.begin(), g.y.end()),
        z.insert(z.end(), g.z.begin(), g.z.end());
  const int total = int(x.size());
  mk.resize(total);
  ff::marker_sort ms;
  ms.resize(total, n, 1);
  for (int p = 0; p < total; ++p) ms.key[p] = ms.cell_of(y[p], z[p], 1.0 / n);
  ms.sort_serial();
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> d(-1, 1);
  for (int m = 0; m < total; ++m) {
    const int p = ms.point[m];
    mk.x[m] = T(x[p]), mk.y[m] = T(y[p]), mk.z[m] = T(z[p]);
    for (auto& f : mk.f) f[m] = T(d(rng));
  }
  return mk;
}

// A torus layer's fibers as a group block (X, f), its law and ds.
template <class T>
struct layer {
  ff::fiber_block<T> X, f;
  ff::tension_law<T> law;
  T ds;
  explicit layer(const ff::group_init& g)
      : X(g.nf, g.np), f(g.nf, g.np), law{g.law.kind, T(g.law.k), T(g.law.t0)}, ds(T(g.ds)) {
    for (int k = 0; k < g.np; ++k)
      for (int l = 0; l < g.nf; ++l) {
        const size_t s = size_t(k) * g.nf + l;
        const auto d = X.view().at(k, l);
        X.x[d] = T(g.x[s]), X.y[d] = T(g.y[s]), X.z[d] = T(g.z[s]);
      }
    X.fill_padding();
  }
};

}  // namespace ffb
