// Newton's correction: the blocks (76)-(79) of I - lam df/dX, with the tethers' lam kappa I and
// an open fiber's bending lam kappa / ds^4 P (bending.hpp), and the solve that takes them:
// periodic or open block-tridiagonal, or block-pentadiagonal with bending.
#pragma once
#include <cassert>

#include "kernels/bending.hpp"
#include "kernels/block_tridiag.hpp"

namespace ff::ref {

// (77)-(79) from the segment blocks S[k + 1] = lam G(X_{k+1} - X_k)/ds, k = 0..np-1, with
// S[0] = S[np] (the segment before point 0): A_k = S[k], C_k = S[k + 1], B_k = I + A_k + C_k,
// formed on the fly (T may be a SIMD batch).
template <class T>
blocks3<T> newton_blocks(const mat3<T>* S, int k) {
  return {S[k], identity3<T>() + S[k] + S[k + 1], S[k + 1]};
}

// One Newton correction Z from R: the blocks (77)-(79) plus lam kappa_k I of the tethers (T a
// lane batch, kappa(k) its lanes' stiffness), the open or the periodic solve; with prm.bending
// (requires prm.open: fibers of spacing ds), its rows plus lam kappa / ds^4 P, the
// pentadiagonal solve.
template <class T, class P, class Kappa>
void newton_solve(const P& prm, const mat3<T>* S, Kappa&& kappa, const vec3<T>* R, vec3<T>* Z,
                  block_work<T>& bw, int np, decltype(prm.lam) ds) {
  const auto blocks = [&](int k) {
    blocks3<T> b = newton_blocks(S, k);
    if (prm.kappa && !prm.explicit_tethers) {
      const T d = T(prm.lam) * kappa(k);
      b.B.a[0][0] += d, b.B.a[1][1] += d, b.B.a[2][2] += d;
    }
    return b;
  };
  using S1 = decltype(prm.lam);
  if (prm.bending != S1(0)) {  // + lam kappa/ds^4 P (an open fiber's), in the + convention
    assert(prm.open && "bending acts on open fibers only (the scene refuses it on closed ones)");
    const S1 cb = prm.lam * bending_scale(prm.bending, ds);
    const auto c = [&](int k, int j) {
      return T(S1(cb * S1(bending_coef(k, j, np)))) * identity3<T>();
    };
    const auto rows = [&](int k) {
      const blocks3<T> b = blocks(k);
      return blocks5<T>{c(k, -2), c(k, -1) - b.A, b.B + c(k, 0), c(k, 1) - b.C, c(k, 2)};
    };
    return block_pentadiag(np, rows, R, Z, bw);
  }
  if (prm.open)
    block_tridiag(np, blocks, R, Z, bw);
  else
    periodic_block_tridiag(np, blocks, R, Z, bw);
}

}  // namespace ff::ref
