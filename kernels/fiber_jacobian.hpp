// The implicit coupling's fiber kernels: the force's Jacobian K = df/dX (67), (75)-(78) applied
// to a displacement z, and its preconditioner, the Newton matrix (76)-(79) at X with a chosen
// lam: Z = (I - lam K(X))^-1 R. Tethers add -kappa z to K z (unless explicit: then no term),
// bending -kappa/ds^4 P z (bending.hpp: the force is linear in X).
#pragma once
#include "kernels/newton.hpp"

namespace ff {
namespace ref {

// (75)-(78): (K z)_k = (G(X_{k+1}-X_k)(z_{k+1}-z_k) + G(X_{k-1}-X_k)(z_{k-1}-z_k))/ds - kappa_k
// z_k, of fiber l into out. prm: open, kappa, explicit_tethers (lam is not used).
template <class T>
void fiber_jacobian(const tension_law<T>& law, T ds, const newton_params<T>& prm,
                    const fiber_view<const T>& X, const fiber_view<const T>& z,
                    const fiber_view<T>& out, int l) {
  const int np = X.np;
  const mat3<T> none = T(0) * identity3<T>();
  const auto G = [&](int k) {  // segment k+1/2 (G is even: the same from either end)
    if (prm.open && k == np - 1) return none;
    return link_jacobian(law, point_of(X, (k + 1) % np, l) - point_of(X, k, l), ds);
  };
  mat3<T> gp = G(np - 1);
  for (int k = 0; k < np; ++k) {
    const mat3<T> gn = G(k);
    const vec3<T> zk = point_of(z, k, l);
    const vec3<T> dn = point_of(z, (k + 1) % np, l) - zk,
                  dp = point_of(z, (k + np - 1) % np, l) - zk;
    vec3<T> v = (T(1) / ds) * (gn * dn + gp * dp);
    if (prm.kappa && !prm.explicit_tethers) v = v - prm.kappa[X.at(k, l)] * zk;
    if (prm.bending != T(0))
      v = v - bending_scale(prm.bending, ds) *
                  bending_row<T, T>(k, np, [&](int i) { return point_of(z, i, l); });
    const index_t q = out.at(k, l);
    out.x[q] = v.x, out.y[q] = v.y, out.z[q] = v.z;
    gp = gn;
  }
}

// (76)-(79) at X with prm.lam: (I - lam K(X)) Z = R for fiber l, by the paper's block solve.
template <class T>
void coupling_precondition(const tension_law<T>& law, T ds, const newton_params<T>& prm,
                           const fiber_view<const T>& X, const fiber_view<const T>& R,
                           const fiber_view<T>& Z, int l, newton_work<T>& w) {
  const int np = X.np;
  for (int k = 0; k < np; ++k) {
    const index_t q = X.at(k, l);
    w.x[k] = X.x[q], w.y[k] = X.y[q], w.z[k] = X.z[q];
    w.R[k] = point_of(R, k, l);
  }
  newton_matrices(law, ds, prm.lam, w, prm.open);
  const auto kappa = [&](int k) { return prm.kappa[X.at(k, l)]; };
  newton_solve(prm, w.S.data(), kappa, w.R.data(), w.Z.data(), w.bw, np, ds);
  for (int k = 0; k < np; ++k) {
    const index_t q = Z.at(k, l);
    Z.x[q] = w.Z[k].x, Z.y[q] = w.Z[k].y, Z.z[q] = w.Z[k].z;
  }
}

}  // namespace ref

namespace simd {

// ref::fiber_jacobian on the fibers l0 .. l0 + width - 1 in lockstep (l0 a multiple of width).
template <class T>
void fiber_jacobian(const tension_law<T>& law, T ds, const newton_params<T>& prm,
                    const fiber_view<const T>& X, const fiber_view<const T>& z,
                    const fiber_view<T>& out, int l0) {
  using V = vec<T>;
  const int np = X.np;
  const mat3<V> none = V(T(0)) * identity3<V>();
  const V inv(T(1) / ds);
  const auto G = [&](int k) {
    if (prm.open && k == np - 1) return none;
    return link_jacobian(law, load_point(X, (k + 1) % np, l0) - load_point(X, k, l0), ds);
  };
  mat3<V> gp = G(np - 1);
  for (int k = 0; k < np; ++k) {
    const mat3<V> gn = G(k);
    const vec3<V> zk = load_point(z, k, l0);
    const vec3<V> dn = load_point(z, (k + 1) % np, l0) - zk;
    const vec3<V> dp = load_point(z, (k + np - 1) % np, l0) - zk;
    vec3<V> v = inv * (gn * dn + gp * dp);
    if (prm.kappa && !prm.explicit_tethers) v = v - load_a(prm.kappa + X.at(k, l0)) * zk;
    if (prm.bending != T(0))
      v = v - V(bending_scale(prm.bending, ds)) *
                  bending_row<V, T>(k, np, [&](int i) { return load_point(z, i, l0); });
    const index_t q = out.at(k, l0);
    store_a(out.x + q, v.x), store_a(out.y + q, v.y), store_a(out.z + q, v.z);
    gp = gn;
  }
}

// ref::coupling_precondition on the lanes l0 .. l0 + width - 1.
template <class T>
void coupling_precondition(const tension_law<T>& law, T ds, const newton_params<T>& prm,
                           const fiber_view<const T>& X, const fiber_view<const T>& R,
                           const fiber_view<T>& Z, int l0, newton_work<T>& w) {
  const int np = X.np;
  for (int k = 0; k < np; ++k) {
    const vec3<vec<T>> p = load_point(X, k, l0);
    w.x[k] = p.x, w.y[k] = p.y, w.z[k] = p.z;
    w.R[k] = load_point(R, k, l0);
  }
  newton_matrices(law, ds, prm.lam, w, prm.open);
  const auto kappa = [&](int k) { return load_a(prm.kappa + X.at(k, l0)); };
  ref::newton_solve(prm, w.S.data(), kappa, w.R.data(), w.Z.data(), w.bw, np, ds);
  for (int k = 0; k < np; ++k) {
    const index_t q = Z.at(k, l0);
    store_a(Z.x + q, w.Z[k].x), store_a(Z.y + q, w.Z[k].y), store_a(Z.z + q, w.Z[k].z);
  }
}

}  // namespace simd
}  // namespace ff
