// Block-tridiagonal 3x3 solves: periodic (76), reduced by (80)-(85) to four non-periodic solves
// with shared coefficients and one 3x3 system, and an open fiber's (non-periodic) one. T may be
// a SIMD batch: lanes = fibers.
#pragma once
#include <vector>

#include "kernels/mat3.hpp"

namespace ff::ref {

template <class T>
struct block_work {
  std::vector<mat3<T>> E, Q;  // E_k = B'_k^-1 C_k;  Q_k first three columns of M_k
  std::vector<vec3<T>> Y;     // Y_k last column of M_k
  void resize(int np) {
    E.resize(np);
    Q.resize(np + 1);
    Y.resize(np + 1);
  }
};

template <class T>
struct blocks3 {
  mat3<T> A, B, C;
};

// Solves -A_k Z_{k-1} + B_k Z_k - C_k Z_{k+1} = R_k, k = 0..np-1 modulo np (np >= 3), with the
// blocks of row k from abc(k) (so they may be formed on the fly, never stored).
template <class T, class Blocks>
void periodic_block_tridiag(int np, Blocks&& abc, const vec3<T>* R, vec3<T>* Z, block_work<T>& w) {
  // (80): -A_k M_{k-1} + B_k M_k - C_k M_{k+1} = (0|0|0|R_k), k = 1..np-1, M_0 = M_np = (I|0).
  // Block LU forward sweep: M_k = g_k + E_k M_{k+1}, with g_0 = M_0 and E_0 = 0.
  mat3<T> E_prev = T(0) * identity3<T>(), gQ_prev = identity3<T>();
  vec3<T> gY_prev{0, 0, 0};
  for (int k = 1; k < np; ++k) {
    const blocks3<T> b = abc(k);
    const mat3<T> Binv = inverse(b.B - b.A * E_prev);
    w.E[k] = Binv * b.C;
    w.Q[k] = Binv * (b.A * gQ_prev);
    w.Y[k] = Binv * (R[k] + b.A * gY_prev);
    E_prev = w.E[k];
    gQ_prev = w.Q[k];
    gY_prev = w.Y[k];
  }
  // Back substitution from M_np = (I|0).
  w.Q[np] = identity3<T>();
  w.Y[np] = {0, 0, 0};
  for (int k = np - 1; k >= 1; --k) {
    w.Q[k] = w.Q[k] + w.E[k] * w.Q[k + 1];
    w.Y[k] = w.Y[k] + w.E[k] * w.Y[k + 1];
  }
  // (85): (B_0 - A_0 Q_{np-1} - C_0 Q_1) alpha = R_0 + A_0 Y_{np-1} + C_0 Y_1
  const blocks3<T> b0 = abc(0);
  const mat3<T> S = b0.B - b0.A * w.Q[np - 1] - b0.C * w.Q[1];
  const vec3<T> alpha = inverse(S) * (R[0] + b0.A * w.Y[np - 1] + b0.C * w.Y[1]);
  // (81): Z_k = Q_k alpha + Y_k, and Z_0 = alpha.
  Z[0] = alpha;
  for (int k = 1; k < np; ++k) Z[k] = w.Q[k] * alpha + w.Y[k];
}

// An open fiber's system (80) without the periodic correction: -A_k Z_{k-1} + B_k Z_k - C_k
// Z_{k+1} = R_k, k = 0..np-1 (np >= 2), with A_0 and C_{np-1} not used (taken as 0). Block
// Thomas: Z_k = Y_k + E_k Z_{k+1}.
template <class T, class Blocks>
void block_tridiag(int np, Blocks&& abc, const vec3<T>* R, vec3<T>* Z, block_work<T>& w) {
  mat3<T> E_prev = T(0) * identity3<T>();
  vec3<T> Y_prev{0, 0, 0};
  for (int k = 0; k < np; ++k) {
    const blocks3<T> b = abc(k);
    const mat3<T> Binv = k == 0 ? inverse(b.B) : inverse(b.B - b.A * E_prev);
    w.E[k] = k + 1 < np ? Binv * b.C : T(0) * identity3<T>();
    w.Y[k] = k == 0 ? Binv * R[k] : Binv * (R[k] + b.A * Y_prev);
    E_prev = w.E[k], Y_prev = w.Y[k];
  }
  Z[np - 1] = w.Y[np - 1];
  for (int k = np - 2; k >= 0; --k) Z[k] = w.Y[k] + w.E[k] * Z[k + 1];
}

template <class T>
struct blocks5 {
  mat3<T> E, A, B, C, D;  // row k's blocks at columns k-2 .. k+2
};

// An open fiber's block-pentadiagonal system (with bending, bending.hpp): E_k Z_{k-2} + A_k
// Z_{k-1} + B_k Z_k + C_k Z_{k+1} + D_k Z_{k+2} = R_k, k = 0..np-1 (np >= 1; blocks outside
// the matrix not used), rows from ebcd(k). Block elimination without pivoting (the Newton
// matrix is symmetric positive definite): each row becomes Z_k + E'_k Z_{k+1} + Q_k Z_{k+2} =
// Y_k, then back substitution. w.E, w.Q, w.Y hold E'_k, Q_k, Y_k.
template <class T, class Blocks>
void block_pentadiag(int np, Blocks&& ebcd, const vec3<T>* R, vec3<T>* Z, block_work<T>& w) {
  const mat3<T> zero = T(0) * identity3<T>();
  for (int k = 0; k < np; ++k) {
    const blocks5<T> b = ebcd(k);
    mat3<T> A = k >= 1 ? b.A : zero, B = b.B;
    vec3<T> r = R[k];
    if (k >= 2) A = A - b.E * w.E[k - 2], B = B - b.E * w.Q[k - 2], r = r - b.E * w.Y[k - 2];
    mat3<T> C = k + 1 < np ? b.C : zero;
    if (k >= 1) B = B - A * w.E[k - 1], C = C - A * w.Q[k - 1], r = r - A * w.Y[k - 1];
    const mat3<T> inv = inverse(B);
    w.E[k] = inv * C;
    w.Q[k] = k + 2 < np ? inv * b.D : zero;
    w.Y[k] = inv * r;
  }
  for (int k = np - 1; k >= 0; --k) {
    Z[k] = w.Y[k];
    if (k + 1 < np) Z[k] = Z[k] - w.E[k] * Z[k + 1];
    if (k + 2 < np) Z[k] = Z[k] - w.Q[k] * Z[k + 2];
  }
}

// The same with the blocks stored in three arrays.
template <class T>
void periodic_block_tridiag(int np, const mat3<T>* A, const mat3<T>* B, const mat3<T>* C,
                            const vec3<T>* R, vec3<T>* Z, block_work<T>& w) {
  periodic_block_tridiag(
      np,
      [&](int k) {
        return blocks3<T>{A[k], B[k], C[k]};
      },
      R, Z, w);
}
template <class T>
void block_tridiag(int np, const mat3<T>* A, const mat3<T>* B, const mat3<T>* C, const vec3<T>* R,
                   vec3<T>* Z, block_work<T>& w) {
  block_tridiag(
      np,
      [&](int k) {
        return blocks3<T>{A[k], B[k], C[k]};
      },
      R, Z, w);
}

}  // namespace ff::ref
