// Implicit fiber forces (44)-(47): Newton on X* = X0 + lam f(X*) (55), one block solve per
// iteration (newton_solve.hpp: the periodic block-tridiagonal (76)-(79), an open fiber's, or
// with bending the block-pentadiagonal one), every fiber of a group to its tolerance.
#pragma once
#include <algorithm>
#include <vector>

#include "kernels/fiber_force.hpp"
#include "kernels/newton_solve.hpp"

namespace ff {

template <class T>
struct newton_params {
  T lam = 0;         // dt^2 * lambda of (46): lam = dt^2 beta dq ds (3/(8h))^3 / rho
  T tol = 0;         // stop when max_k |R_k| <= tol (a length)
  int max_iter = 0;  // a fiber above tol (or NaN) after max_iter + fixed_point iterations fails
  // Up to this many first iterations may be fixed-point steps X <- X0 + lam f(X) (one force
  // evaluation, no solve), kept while each cuts the residual at least 10x; a fiber whose step
  // does not is put back and goes on with Newton. 0: Newton only. The iteration counts
  // reported include the fixed-point steps.
  int fixed_point = 0;
  // Start from X0 + lam f with f as given on entry (the last step's f*: a warm start), else X0.
  bool warm = false;
  bool open = false;  // open fibers: no link from point np-1 to 0, (80) without (81)-(85)
  // Tethers: the force -kappa (X - Y) on element q = at(k, l), kappa[q] >= 0 (0: none), Y the
  // anchor at t^{n+1}; implicit, its Jacobian a diagonal lam kappa I in each block B_k.
  const T* kappa = nullptr;
  fiber_view<const T> anchor{};
  bool explicit_tethers = false;  // instead, -kappa (X0 - Y): no Jacobian term (for comparison)
  // An open fiber's bending stiffness kappa (bending.hpp; 0: none): its force -kappa/ds^4 P X
  // in f, its Jacobian lam kappa/ds^4 P in the blocks (then a block-pentadiagonal solve).
  T bending = 0;
};

namespace ref {

template <class T>
struct newton_work {
  std::vector<T> x, y, z, fx, fy, fz, xs, ys, zs;  // xs..zs: X before a fixed-point step
  std::vector<vec3<T>> R, Z;
  long solves = 0;         // block solves so far (for tests and diagnostics)
  std::vector<mat3<T>> S;  // np + 1 segment blocks (see newton_blocks)
  block_work<T> bw;
  void resize(int np) {
    for (auto* v : {&x, &y, &z, &fx, &fy, &fz, &xs, &ys, &zs}) v->assign(np, T(0));
    R.resize(np);
    Z.resize(np);
    S.resize(np + 1);
    bw.resize(np);
  }
  blocks3<T> blocks(int k) const { return newton_blocks(S.data(), k); }
};

// (73): R_k = X0_k + lam f_k(X) - X_k, f the fiber's force plus its tethers'; returns
// max_k |R_k|, NaN if any |R_k| is (max drops NaN).
template <class T>
T newton_residual(const tension_law<T>& law, T ds, const newton_params<T>& prm,
                  const fiber_view<const T>& X0, int l, newton_work<T>& w) {
  const int np = X0.np;
  const T lam = prm.lam;
  fiber_view<const T> X{w.x.data(), w.y.data(), w.z.data(), np, 1, 1};
  const fiber_view<T> f{w.fx.data(), w.fy.data(), w.fz.data(), np, 1, 1};
  fiber_force(law, ds, X, f, -1, prm.open);
  bending_force(prm.bending, ds, X, f);
  T res = 0, sum = 0;
  for (int k = 0; k < np; ++k) {
    if (prm.kappa) {  // -kappa (X - Y)
      const T kap = prm.kappa[X0.at(k, l)];
      const vec3<T> x = prm.explicit_tethers ? point_of(X0, k, l) : vec3<T>{w.x[k], w.y[k], w.z[k]};
      const vec3<T> d = x - point_of(prm.anchor, k, l);
      w.fx[k] -= kap * d.x, w.fy[k] -= kap * d.y, w.fz[k] -= kap * d.z;
    }
    const vec3<T> x0 = point_of(X0, k, l);
    w.R[k] = x0 + lam * vec3<T>{w.fx[k], w.fy[k], w.fz[k]} - vec3<T>{w.x[k], w.y[k], w.z[k]};
    const T r = norm(w.R[k]);
    res = std::max(res, r), sum += r;
  }
  return std::isnan(sum) ? sum : res;
}

// (76)-(79) with erratum 2: A_k = lam G(X_{k-1}-X_k)/ds, C_k = lam G(X_{k+1}-X_k)/ds, B = I+A+C.
// An open fiber has no segment np-1/2: S[0] = S[np] = 0.
template <class T>
void newton_matrices(const tension_law<T>& law, T ds, T lam, newton_work<T>& w, bool open = false) {
  const int np = int(w.x.size());
  for (int k = 0; k < np - int(open); ++k) {
    const int k1 = (k + 1) % np;
    const vec3<T> r{w.x[k1] - w.x[k], w.y[k1] - w.y[k], w.z[k1] - w.z[k]};
    w.S[k + 1] = (lam / ds) * link_jacobian(law, r, ds);  // segment k+1/2 (G is even)
  }
  if (open) w.S[np] = T(0) * identity3<T>();
  w.S[0] = w.S[np];
}

// Newton for fiber l from the guess X0 (or, prm.warm, X0 + lam f with f as given); writes
// f(X*) into f. Returns its iterations (fixed-point
// steps and Newton solves), or -1 if it did not reach tol within max_iter + fixed_point.
template <class T>
int newton_fiber(const tension_law<T>& law, T ds, const newton_params<T>& prm,
                 const fiber_view<const T>& X0, const fiber_view<T>& f, int l, newton_work<T>& w) {
  const int np = X0.np;
  const fiber_view<const T> f0{f.x, f.y, f.z, f.np, f.nf, f.ld};
  for (int k = 0; k < np; ++k) {  // the guess X0 (+ lam f, warm)
    const vec3<T> p =
        prm.warm ? point_of(X0, k, l) + prm.lam * point_of(f0, k, l) : point_of(X0, k, l);
    w.x[k] = p.x, w.y[k] = p.y, w.z[k] = p.z;
  }
  int it = 0;
  bool fp = prm.fixed_point > 0;
  const auto kappa = [&](int k) { return prm.kappa[X0.at(k, l)]; };
  for (T r = newton_residual(law, ds, prm, X0, l, w); !(r <= prm.tol);) {
    if (it == prm.max_iter + prm.fixed_point) return -1;
    fp = fp && it < prm.fixed_point;
    if (fp) {  // X <- X + R = X0 + lam f(X)
      w.xs = w.x, w.ys = w.y, w.zs = w.z;
      for (int k = 0; k < np; ++k) w.x[k] += w.R[k].x, w.y[k] += w.R[k].y, w.z[k] += w.R[k].z;
    } else {
      newton_matrices(law, ds, prm.lam, w, prm.open);
      newton_solve(prm, w.S.data(), kappa, w.R.data(), w.Z.data(), w.bw, np, ds);
      for (int k = 0; k < np; ++k) w.x[k] += w.Z[k].x, w.y[k] += w.Z[k].y, w.z[k] += w.Z[k].z;
      ++w.solves;
    }
    const T rn = newton_residual(law, ds, prm, X0, l, w);
    if (fp && !(rn <= T(0.1) * r)) {  // not contracting: back, and Newton from there
      w.x = w.xs, w.y = w.ys, w.z = w.zs, fp = false;
      r = newton_residual(law, ds, prm, X0, l, w);
    } else {
      r = rn;
    }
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

namespace ff::simd {

// One lane-batch of width<T> fibers in lockstep.
template <class T>
struct newton_work {
  using V = vec<T>;
  std::vector<V> x, y, z, fx, fy, fz, xs, ys, zs;
  std::vector<vec3<V>> R, Z;
  long solves = 0;         // lane-batch solves so far
  std::vector<mat3<V>> S;  // as ref::newton_work
  ref::block_work<V> bw;
  void resize(int np) {
    for (auto* v : {&x, &y, &z, &fx, &fy, &fz, &xs, &ys, &zs}) v->assign(np, V(T(0)));
    R.resize(np), Z.resize(np);
    S.resize(np + 1);
    bw.resize(np);
  }
};

// (73) for the lanes: R = X0 + lam f(X) - X; returns max_k |R_k| per lane (NaN as ref::).
template <class T>
vec<T> newton_residual(const tension_law<T>& law, T ds, const newton_params<T>& prm,
                       const fiber_view<const T>& X0, int l0, newton_work<T>& w) {
  using V = vec<T>;
  const int np = X0.np;
  const V inv(T(1) / ds), lv(prm.lam), zero(T(0));
  auto X = [&](int k) { return vec3<V>{w.x[k], w.y[k], w.z[k]}; };
  const vec3<V> none{zero, zero, zero};
  vec3<V> gprev = prm.open ? none : link_force(law, X(0) - X(np - 1), ds);
  V res(T(0)), sum(T(0));
  const V cb(prm.bending != T(0) ? bending_scale(prm.bending, ds) : T(0));
  for (int k = 0; k < np; ++k) {
    const vec3<V> g = prm.open && k == np - 1 ? none : link_force(law, X((k + 1) % np) - X(k), ds);
    vec3<V> fk = inv * (g - gprev);
    if (prm.bending != T(0)) {  // -kappa/ds^4 (P X)_k, as ref::bending_force
      const vec3<V> b = bending_row<V, T>(k, np, X);
      fk.x = fk.x - cb * b.x, fk.y = fk.y - cb * b.y, fk.z = fk.z - cb * b.z;
    }
    if (prm.kappa) {  // -kappa (X - Y), as ref::
      const V kap = load_a(prm.kappa + X0.at(k, l0));
      const vec3<V> d =
          (prm.explicit_tethers ? load_point(X0, k, l0) : X(k)) - load_point(prm.anchor, k, l0);
      fk.x -= kap * d.x, fk.y -= kap * d.y, fk.z -= kap * d.z;
    }
    w.fx[k] = fk.x, w.fy[k] = fk.y, w.fz[k] = fk.z;
    w.R[k] = load_point(X0, k, l0) + lv * fk - X(k);
    const V r = norm(w.R[k]);
    res = xsimd::max(res, r), sum += r;
    gprev = g;
  }
  return xsimd::select(sum != sum, sum, res);
}

template <class T>
void newton_matrices(const tension_law<T>& law, T ds, T lam, newton_work<T>& w, bool open = false) {
  using V = vec<T>;
  const int np = int(w.x.size());
  const V c(lam / ds);
  for (int k = 0; k < np - int(open); ++k) {
    const int k1 = (k + 1) % np;
    w.S[k + 1] =
        c * link_jacobian(law, vec3<V>{w.x[k1] - w.x[k], w.y[k1] - w.y[k], w.z[k1] - w.z[k]}, ds);
  }
  if (open) w.S[np] = V(T(0)) * identity3<V>();
  w.S[0] = w.S[np];
}

// Newton on the fibers l0 .. l0 + width - 1 in lockstep, until every lane meets tol; converged
// lanes are masked (their X, hence f, no longer change). Returns the max iterations of a lane,
// or -1 if a lane is still above tol (or NaN) after max_iter + fixed_point.
template <class T>
int newton_lanes(const tension_law<T>& law, T ds, const newton_params<T>& prm,
                 const fiber_view<const T>& X0, const fiber_view<T>& f, int l0, newton_work<T>& w) {
  using V = vec<T>;
  const int np = X0.np;
  const fiber_view<const T> f0{f.x, f.y, f.z, f.np, f.nf, f.ld};
  for (int k = 0; k < np; ++k) {  // the guess, as ref::newton_fiber
    const vec3<V> p = prm.warm ? load_point(X0, k, l0) + V(prm.lam) * load_point(f0, k, l0)
                               : load_point(X0, k, l0);
    w.x[k] = p.x, w.y[k] = p.y, w.z[k] = p.z;
  }
  int it = 0;
  using M = typename V::batch_bool_type;
  M fp(prm.fixed_point > 0);  // lanes still taking fixed-point steps (as ref::newton_fiber)
  V r = newton_residual(law, ds, prm, X0, l0, w);
  const auto kappa = [&](int k) { return load_a(prm.kappa + X0.at(k, l0)); };
  for (;;) {
    const M active = !(r <= V(prm.tol));  // a NaN residual stays active, and fails
    if (!xsimd::any(active)) break;
    if (it == prm.max_iter + prm.fixed_point) return -1;
    if (it >= prm.fixed_point) fp = M(false);
    const M fpa = active & fp, nwa = active & !fp;
    if (xsimd::any(nwa)) {
      newton_matrices(law, ds, prm.lam, w, prm.open);
      ref::newton_solve(prm, w.S.data(), kappa, w.R.data(), w.Z.data(), w.bw, np, ds);
      ++w.solves;
    }
    if (xsimd::any(fpa)) w.xs = w.x, w.ys = w.y, w.zs = w.z;
    for (int k = 0; k < np; ++k) {  // Newton lanes X + Z, fixed-point lanes X + R
      w.x[k] = xsimd::select(nwa, w.x[k] + w.Z[k].x, xsimd::select(fpa, w.x[k] + w.R[k].x, w.x[k]));
      w.y[k] = xsimd::select(nwa, w.y[k] + w.Z[k].y, xsimd::select(fpa, w.y[k] + w.R[k].y, w.y[k]));
      w.z[k] = xsimd::select(nwa, w.z[k] + w.Z[k].z, xsimd::select(fpa, w.z[k] + w.R[k].z, w.z[k]));
    }
    const V rn = newton_residual(law, ds, prm, X0, l0, w);
    const M bad = fpa & !(rn <= V(T(0.1)) * r);  // not contracting: back, and Newton
    if (xsimd::any(bad)) {
      for (int k = 0; k < np; ++k) {
        w.x[k] = xsimd::select(bad, w.xs[k], w.x[k]);
        w.y[k] = xsimd::select(bad, w.ys[k], w.y[k]);
        w.z[k] = xsimd::select(bad, w.zs[k], w.z[k]);
      }
      fp = fp & !bad;
      r = newton_residual(law, ds, prm, X0, l0, w);
    } else {
      r = rn;
    }
    ++it;
  }
  for (int k = 0; k < np; ++k) {
    const index_t q = f.at(k, l0);
    store_a(f.x + q, w.fx[k]), store_a(f.y + q, w.fy[k]), store_a(f.z + q, w.fz[k]);
  }
  return it;
}

// Same contract as ref::implicit_force, with simd::newton_work. Lane batches that hold only
// padding fibers are skipped; the padding lanes of a mixed batch run along (copies of a real
// fiber) and their f is never used.
template <class T>
int implicit_force(const tension_law<T>& law, T ds, const newton_params<T>& prm,
                   const fiber_view<const T>& X0, const fiber_view<T>& f, newton_work<T>& w) {
  int worst = 0;
  for (int l0 = 0; l0 < X0.nf; l0 += width<T>) {
    const int it = newton_lanes(law, ds, prm, X0, f, l0, w);
    if (it < 0) return -1;
    worst = std::max(worst, it);
  }
  return worst;
}

}  // namespace ff::simd
