// Stress-strain laws sigma (35), (58)-(61), the link force g (37)/(57) and its Jacobian G (67).
#pragma once
#include <cmath>

#include "kernels/mat3.hpp"
#include "kernels/simd.hpp"

namespace ff {

enum class law_kind { linear, quadratic, slack };

// sigma(t) of the stretch t = |dX/ds|: tension per unit transverse length of a layer.
//   linear:    k t              (zero rest length)
//   quadratic: k t^2            (zero rest length, satisfies (58)-(61))
//   slack:     k (t - t0)^2 for t > t0, else 0   (rest stretch t0: prestressed walls)
// plus an active tension ka t^2 (a contractile fiber's a(t) k_a; 0 for a passive one), so that
// every activation keeps (58)-(61).
template <class T>
struct tension_law {
  law_kind kind = law_kind::slack;
  T k = 1;
  T t0 = 0;
  T ka = 0;
  T sigma(T t) const { return ka != T(0) ? passive(t) + ka * t * t : passive(t); }
  T dsigma(T t) const { return ka != T(0) ? dpassive(t) + T(2) * ka * t : dpassive(t); }
  T passive(T t) const {
    switch (kind) {
      case law_kind::linear:
        return k * t;
      case law_kind::quadratic:
        return k * t * t;
      default:
        return t > t0 ? k * (t - t0) * (t - t0) : T(0);
    }
  }
  // The stored energy per unit reference length of a link at stretch t: the integral of sigma
  // from 0 (linear k t^2 / 2, quadratic k t^3 / 3, slack k (t - t0)^3 / 3 above t0; active
  // ka t^3 / 3). A layer's energy: the sum over its links of dq ds energy(t).
  double energy(double t) const {
    const double kk = double(k), a = double(ka) * t * t * t / 3;
    switch (kind) {
      case law_kind::linear:
        return kk * t * t / 2 + a;
      case law_kind::quadratic:
        return kk * t * t * t / 3 + a;
      default:
        return (t > double(t0) ? kk * (t - t0) * (t - t0) * (t - t0) / 3 : 0.0) + a;
    }
  }
  T dpassive(T t) const {
    switch (kind) {
      case law_kind::linear:
        return k;
      case law_kind::quadratic:
        return T(2) * k * t;
      default:
        return t > t0 ? T(2) * k * (t - t0) : T(0);
    }
  }
};

namespace ref {

// (37): g(r) = r/|r| sigma(|r|/ds)
template <class T>
vec3<T> link_force(const tension_law<T>& law, vec3<T> r, T ds) {
  const T len = norm(r);
  if (len == T(0)) return {0, 0, 0};
  return (law.sigma(len / ds) / len) * r;
}

// (67): G_ij = (delta_ij - r_i r_j/|r|^2) sigma/|r| + (r_i r_j/|r|^2) sigma'/ds; G(0) =
// sigma'(0)/ds I
template <class T>
mat3<T> link_jacobian(const tension_law<T>& law, vec3<T> r, T ds) {
  const T len = norm(r);
  if (len == T(0)) return (law.dsigma(T(0)) / ds) * identity3<T>();
  const T t = len / ds;
  const T across = law.sigma(t) / len, along = law.dsigma(t) / ds;
  const T e[3] = {r.x / len, r.y / len, r.z / len};
  mat3<T> G;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      G.a[i][j] = ((i == j ? T(1) : T(0)) - e[i] * e[j]) * across + e[i] * e[j] * along;
  return G;
}

}  // namespace ref
}  // namespace ff

namespace ff::simd {

// sigma and sigma' of a law on lanes of stretches t (the passive part, then the active one).
template <class T>
vec<T> passive_sigma(const tension_law<T>& law, const vec<T>& t) {
  const vec<T> k(law.k);
  switch (law.kind) {
    case law_kind::linear:
      return k * t;
    case law_kind::quadratic:
      return k * t * t;
    default: {
      const vec<T> d = t - vec<T>(law.t0);
      return xsimd::select(t > vec<T>(law.t0), k * d * d, vec<T>(T(0)));
    }
  }
}
template <class T>
vec<T> passive_dsigma(const tension_law<T>& law, const vec<T>& t) {
  const vec<T> k(law.k);
  switch (law.kind) {
    case law_kind::linear:
      return k;
    case law_kind::quadratic:
      return vec<T>(T(2)) * k * t;
    default: {
      const vec<T> d = t - vec<T>(law.t0);
      return xsimd::select(t > vec<T>(law.t0), vec<T>(T(2)) * k * d, vec<T>(T(0)));
    }
  }
}

template <class T>
vec<T> sigma(const tension_law<T>& law, const vec<T>& t) {
  return law.ka != T(0) ? passive_sigma(law, t) + vec<T>(law.ka) * t * t : passive_sigma(law, t);
}
template <class T>
vec<T> dsigma(const tension_law<T>& law, const vec<T>& t) {
  return law.ka != T(0) ? passive_dsigma(law, t) + vec<T>(T(2) * law.ka) * t
                        : passive_dsigma(law, t);
}

// (37) on lanes, the same operations as ref::link_force.
template <class T>
vec3<vec<T>> link_force(const tension_law<T>& law, const vec3<vec<T>>& r, T ds) {
  const vec<T> len = norm(r), zero(T(0));
  const vec<T> coef = xsimd::select(len == zero, zero, sigma(law, len / vec<T>(ds)) / len);
  return coef * r;
}

// (67) on lanes, the same operations as ref::link_jacobian (so the lanes agree with it bit for
// bit); G(0) = sigma'(0)/ds I.
template <class T>
mat3<vec<T>> link_jacobian(const tension_law<T>& law, const vec3<vec<T>>& r, T ds) {
  const vec<T> len = norm(r), zero(T(0)), one(T(1)), dsv(ds);
  const auto pos = len > zero;
  const vec<T> safe = xsimd::select(pos, len, one);
  const vec<T> t = len / dsv;
  const vec<T> across = xsimd::select(pos, sigma(law, t) / safe, vec<T>(law.dsigma(T(0)) / ds));
  const vec<T> along = dsigma(law, t) / dsv;
  const vec<T> e[3] = {xsimd::select(pos, r.x / safe, zero), xsimd::select(pos, r.y / safe, zero),
                       xsimd::select(pos, r.z / safe, zero)};
  mat3<vec<T>> G;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      G.a[i][j] = ((i == j ? one : zero) - e[i] * e[j]) * across + e[i] * e[j] * along;
  return G;
}

}  // namespace ff::simd
