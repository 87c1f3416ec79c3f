// Fiber force density (34)-(38)/(56): f_k = (g(X_{k+1} - X_k) + g(X_{k-1} - X_k)) / ds.
#pragma once
#include "kernels/tension.hpp"
#include "layout/fibers.hpp"

namespace ff::ref {

template <class T>
vec3<T> point_of(const fiber_view<const T>& X, int k, int l) {
  const index_t q = X.at(k, l);
  return {X.x[q], X.y[q], X.z[q]};
}

// Force of fiber l into f; every real fiber when l < 0. Closed fibers: indices modulo np; open
// ones (open = true): the ends have one link each (no link from point np-1 to point 0).
template <class T>
void fiber_force(const tension_law<T>& law, T ds, const fiber_view<const T>& X,
                 const fiber_view<T>& f, int l = -1, bool open = false) {
  const int l0 = l < 0 ? 0 : l, l1 = l < 0 ? X.nf : l + 1;
  for (int fib = l0; fib < l1; ++fib)
    for (int k = 0; k < X.np; ++k) {
      const vec3<T> p = point_of(X, k, fib);
      const vec3<T> next = point_of(X, (k + 1) % X.np, fib);
      const vec3<T> prev = point_of(X, (k + X.np - 1) % X.np, fib);
      const vec3<T> gn = open && k == X.np - 1 ? vec3<T>{0, 0, 0} : link_force(law, next - p, ds);
      const vec3<T> gp = open && k == 0 ? vec3<T>{0, 0, 0} : link_force(law, prev - p, ds);
      const vec3<T> fk = (T(1) / ds) * (gn + gp);
      const index_t q = f.at(k, fib);
      f.x[q] = fk.x;
      f.y[q] = fk.y;
      f.z[q] = fk.z;
    }
}

}  // namespace ff::ref

namespace ff::simd {

template <class T>
vec3<vec<T>> load_point(const fiber_view<const T>& X, int k, int l) {
  const index_t q = X.at(k, l);
  return {load_a(X.x + q), load_a(X.y + q), load_a(X.z + q)};
}

// Same contract as ref::fiber_force; lanes run over fibers (every lane of the group, padding
// included, is computed). Each link g_{k+1/2} is evaluated once: g(X_{k-1} - X_k) = -g_{k-1/2}
// exactly.
template <class T>
void fiber_force(const tension_law<T>& law, T ds, const fiber_view<const T>& X,
                 const fiber_view<T>& f, int l = -1, bool open = false) {
  if (l >= 0) return ref::fiber_force(law, ds, X, f, l, open);
  const vec<T> inv(T(1) / ds);
  const vec3<vec<T>> zero{vec<T>(T(0)), vec<T>(T(0)), vec<T>(T(0))};
  for (int l0 = 0; l0 < X.ld; l0 += width<T>) {
    vec3<vec<T>> p = load_point(X, 0, l0);
    vec3<vec<T>> gprev = open ? zero : link_force(law, p - load_point(X, X.np - 1, l0), ds);
    for (int k = 0; k < X.np; ++k) {
      const vec3<vec<T>> next = load_point(X, (k + 1) % X.np, l0);
      const vec3<vec<T>> g = open && k == X.np - 1 ? zero : link_force(law, next - p, ds);
      const vec3<vec<T>> fk = inv * (g - gprev);
      const index_t q = f.at(k, l0);
      store_a(f.x + q, fk.x), store_a(f.y + q, fk.y), store_a(f.z + q, fk.z);
      gprev = g, p = next;
    }
  }
}

}  // namespace ff::simd
