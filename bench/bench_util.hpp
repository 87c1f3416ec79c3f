// Shared set-up of the micro-benchmarks: the paper's torus at a given N, random lattice fields.
#pragma once
#include <random>

#include "solver/ib.hpp"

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

// All torus points as a marker set, with random forces.
template <class T>
ff::marker_set<T> torus_markers(int n) {
  ff::marker_set<T> mk;
  const auto groups = torus(n);
  int total = 0;
  for (const auto& g : groups) total += g.nf * g.np;
  mk.resize(total);
  int m = 0;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> d(-1, 1);
  for (const auto& g : groups)
    for (size_t q = 0; q < g.x.size(); ++q, ++m) {
      mk.x[m] = T(g.x[q]), mk.y[m] = T(g.y[q]), mk.z[m] = T(g.z[q]);
      for (auto& f : mk.f) f[m] = T(d(rng));
    }
  return mk;
}

}  // namespace ffb
