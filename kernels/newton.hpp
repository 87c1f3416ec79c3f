// Implicit fiber forces (44)-(47): Newton on X* = X0 + lam f(X*) (55), one periodic
// block-tridiagonal solve (76)-(79) per iteration, every fiber of a group to its tolerance.
#pragma once
#include <algorithm>
#include <vector>

#include "kernels/block_tridiag.hpp"
#include "kernels/fiber_force.hpp"

namespace ff {

template <class T>
struct newton_params {
  T lam = 0;         // dt^2 * lambda of (46): lam = dt^2 beta dq ds (3/(8h))^3 / rho
  T tol = 0;         // stop when max_k |R_k| <= tol (a length)
  int max_iter = 0;  // a fiber still above tol after max_iter solves fails the step
};

namespace ref {

template <class T>
struct newton_work {
  std::vector<T> x, y, z, fx, fy, fz;
  std::vector<vec3<T>> R, Z;
  std::vector<mat3<T>> S, A, B, C;
  block_work<T> bw;
  void resize(int np) {
    for (auto* v : {&x, &y, &z, &fx, &fy, &fz}) v->assign(np, T(0));
    R.resize(np);
    Z.resize(np);
    for (auto* v : {&S, &A, &B, &C}) v->resize(np);
    bw.resize(np);
  }
};

// (73): R_k = X0_k + lam f_k(X) - X_k; returns max_k |R_k|.
template <class T>
T newton_residual(const tension_law<T>& law, T ds, T lam, const fiber_view<const T>& X0, int l,
                  newton_work<T>& w) {
  const int np = X0.np;
  fiber_view<const T> X{w.x.data(), w.y.data(), w.z.data(), np, 1, 1};
  fiber_force(law, ds, X, fiber_view<T>{w.fx.data(), w.fy.data(), w.fz.data(), np, 1, 1});
  T res = 0;
  for (int k = 0; k < np; ++k) {
    const vec3<T> x0 = point_of(X0, k, l);
    w.R[k] = x0 + lam * vec3<T>{w.fx[k], w.fy[k], w.fz[k]} - vec3<T>{w.x[k], w.y[k], w.z[k]};
    res = std::max(res, norm(w.R[k]));
  }
  return res;
}

// (76)-(79) with erratum 2: A_k = lam G(X_{k-1}-X_k)/ds, C_k = lam G(X_{k+1}-X_k)/ds, B = I+A+C.
template <class T>
void newton_matrices(const tension_law<T>& law, T ds, T lam, newton_work<T>& w) {
  const int np = int(w.x.size());
  for (int k = 0; k < np; ++k) {
    const int k1 = (k + 1) % np;
    const vec3<T> r{w.x[k1] - w.x[k], w.y[k1] - w.y[k], w.z[k1] - w.z[k]};
    w.S[k] = (lam / ds) * link_jacobian(law, r, ds);  // segment k+1/2 (G is even)
  }
  for (int k = 0; k < np; ++k) {
    w.A[k] = w.S[(k + np - 1) % np];
    w.C[k] = w.S[k];
    w.B[k] = identity3<T>() + w.A[k] + w.C[k];
  }
}

// Newton for fiber l from the guess X0; writes f(X*) into f. Returns the number of linear
// solves, or -1 if the fiber did not reach tol within max_iter.
template <class T>
int newton_fiber(const tension_law<T>& law, T ds, const newton_params<T>& prm,
                 const fiber_view<const T>& X0, const fiber_view<T>& f, int l, newton_work<T>& w) {
  const int np = X0.np;
  for (int k = 0; k < np; ++k) {
    const vec3<T> p = point_of(X0, k, l);
    w.x[k] = p.x, w.y[k] = p.y, w.z[k] = p.z;
  }
  int it = 0;
  while (newton_residual(law, ds, prm.lam, X0, l, w) > prm.tol) {
    if (it == prm.max_iter) return -1;
    newton_matrices(law, ds, prm.lam, w);
    periodic_block_tridiag(np, w.A.data(), w.B.data(), w.C.data(), w.R.data(), w.Z.data(), w.bw);
    for (int k = 0; k < np; ++k) w.x[k] += w.Z[k].x, w.y[k] += w.Z[k].y, w.z[k] += w.Z[k].z;
    ++it;
  }
  for (int k = 0; k < np; ++k) {  // (47): f* = f(X*), computed by the last residual
    const index_t q = f.at(k, l);
    f.x[q] = w.fx[k], f.y[q] = w.fy[k], f.z[q] = w.fz[k];
  }
  return it;
}

// All real fibers of a group; returns the max iteration count, or -1 if any fiber failed.
template <class T>
int implicit_force(const tension_law<T>& law, T ds, const newton_params<T>& prm,
                   const fiber_view<const T>& X0, const fiber_view<T>& f, newton_work<T>& w) {
  int worst = 0;
  for (int l = 0; l < X0.nf; ++l) {
    const int it = newton_fiber(law, ds, prm, X0, f, l, w);
    if (it < 0) return -1;
    worst = std::max(worst, it);
  }
  return worst;
}

}  // namespace ref
}  // namespace ff
