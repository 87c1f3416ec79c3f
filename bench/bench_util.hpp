// Shared set-up of the micro-benchmarks: the paper's torus at a given N, random lattice fields.
#pragma once
#include <algorithm>
#include <random>
#include <tuple>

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

// All torus points as a marker set, with random forces, in the solver's order: counting-sorted
// by lattice row (plane, then row).
template <class T>
ff::marker_set<T> torus_markers(int n) {
  ff::marker_set<T> mk;
  const auto groups = torus(n);
  int total = 0;
  for (const auto& g : groups) total += g.nf * g.np;
  mk.resize(total);
  std::vector<std::tuple<int, int, double, double, double>> pts;
  for (const auto& g : groups)
    for (size_t q = 0; q < g.x.size(); ++q)
      pts.emplace_back(int(std::floor(g.z[q] * n)), int(std::floor(g.y[q] * n)), g.x[q], g.y[q],
                       g.z[q]);
  std::stable_sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) {
    return std::make_pair(std::get<0>(a), std::get<1>(a)) <
           std::make_pair(std::get<0>(b), std::get<1>(b));
  });
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> d(-1, 1);
  for (int m = 0; m < total; ++m) {
    mk.x[m] = T(std::get<2>(pts[m])), mk.y[m] = T(std::get<3>(pts[m])),
    mk.z[m] = T(std::get<4>(pts[m]));
    for (auto& f : mk.f) f[m] = T(d(rng));
  }
  return mk;
}

}  // namespace ffb
