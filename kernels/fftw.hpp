// FFTW's double and float APIs behind one name: 2D real transforms of z-planes, and the 3D
// transform that times the machine.
#pragma once
#include <fftw3.h>

#include <complex>
#include <cstdlib>
#include <mutex>
#include <string>

#include "kernels/fftw_wisdom.inc"

namespace ff {

// FFTW's planner is not thread-safe: every plan is made under this lock.
inline std::mutex& fftw_planner_mutex() {
  static std::mutex m;
  return m;
}

template <class T>
struct fftw_api;

// FFTW's double (fftw_) and float (fftwf_) APIs differ only in their prefix.
#define FF_FFTW_API(T, P)                                                                      \
  template <>                                                                                  \
  struct fftw_api<T> {                                                                         \
    using plan = P##_plan;                                                                     \
    using cpx = P##_complex;                                                                   \
    /* A 2D r2c (forward) or c2r transform of one n x n plane with real row stride sy. */      \
    static plan plan_plane(int n, int sy, T* r, std::complex<T>* c, bool forward,              \
                           unsigned flags) {                                                   \
      int dims[2] = {n, n}, rem[2] = {n, sy}, cem[2] = {n, n / 2 + 1};                         \
      auto* cc = reinterpret_cast<cpx*>(c);                                                    \
      return forward ? P##_plan_many_dft_r2c(2, dims, 1, r, rem, 1, 0, cc, cem, 1, 0, flags)   \
                     : P##_plan_many_dft_c2r(2, dims, 1, cc, cem, 1, 0, r, rem, 1, 0, flags);  \
    }                                                                                          \
    static void r2c(plan p, T* r, std::complex<T>* c) {                                        \
      P##_execute_dft_r2c(p, r, reinterpret_cast<cpx*>(c));                                    \
    }                                                                                          \
    static void c2r(plan p, std::complex<T>* c, T* r) {                                        \
      P##_execute_dft_c2r(p, reinterpret_cast<cpx*>(c), r);                                    \
    }                                                                                          \
    /* In-place complex 1D transforms of n values at stride `stride`, `count` of them one */   \
    /* element apart (the z-columns of a spectrum row); any alignment. */                      \
    static plan plan_columns(int n, int count, int stride, std::complex<T>* a, int sign,       \
                             unsigned flags) {                                                 \
      auto* c = reinterpret_cast<cpx*>(a);                                                     \
      int dims[1] = {n};                                                                       \
      return P##_plan_many_dft(1, dims, count, c, dims, stride, 1, c, dims, stride, 1, sign,   \
                               flags | FFTW_UNALIGNED);                                        \
    }                                                                                          \
    static void dft(plan p, std::complex<T>* a) {                                              \
      P##_execute_dft(p, reinterpret_cast<cpx*>(a), reinterpret_cast<cpx*>(a));                \
    }                                                                                          \
    static void destroy(plan p) { P##_destroy_plan(p); }                                       \
    static void forget_wisdom() { P##_forget_wisdom(); }                                       \
    static bool import_wisdom(const char* w) { return P##_import_wisdom_from_string(w) != 0; } \
    static std::string export_wisdom() {                                                       \
      char* w = P##_export_wisdom_to_string();                                                 \
      std::string s(w);                                                                        \
      free(w);                                                                                 \
      return s;                                                                                \
    }                                                                                          \
    /* In-place 3D r2c (forward) or c2r of n^3 reals, rows padded to 2 (n/2 + 1): the */       \
    /* yardstick of the timing runs, on FFTW's own threads. */                                 \
    static bool init_threads() { /* once, before any other FFTW call */                        \
      static const bool ready = P##_init_threads() != 0;                                       \
      return ready;                                                                            \
    }                                                                                          \
    static plan plan_3d(int n, T* a, bool forward, int threads, unsigned flags) {              \
      P##_plan_with_nthreads(init_threads() ? threads : 1);                                    \
      auto* c = reinterpret_cast<cpx*>(a);                                                     \
      plan p = forward ? P##_plan_dft_r2c_3d(n, n, n, a, c, flags)                             \
                       : P##_plan_dft_c2r_3d(n, n, n, c, a, flags);                            \
      P##_plan_with_nthreads(1);                                                               \
      return p;                                                                                \
    }                                                                                          \
    static void execute(plan p) { P##_execute(p); }                                            \
  };

FF_FFTW_API(double, fftw)
FF_FFTW_API(float, fftwf)
#undef FF_FFTW_API

// The 2D plane plans of the Poisson solve, made under the planner lock. FFTW_MEASURE picks its
// algorithm by timing, so two runs could round differently; the plans come instead from the
// wisdom shipped in kernels/fftw_wisdom.inc (FFTW_MEASURE plans made once, by build/ff_wisdom,
// on this machine kind: the same algorithm in every run), and else from FFTW_ESTIMATE.
// Either way a run is bitwise reproducible.
template <class T>
bool shipped_wisdom() {  // imported once; false where this FFTW does not take it
  static const bool ok = fftw_api<T>::import_wisdom(sizeof(T) == 8 ? wisdom_double : wisdom_float);
  return ok;
}
// Back to the shipped wisdom alone (after other planning added to FFTW's global wisdom).
template <class T>
void restore_shipped_wisdom() {
  if (!shipped_wisdom<T>()) return;
  fftw_api<T>::forget_wisdom();
  fftw_api<T>::import_wisdom(sizeof(T) == 8 ? wisdom_double : wisdom_float);
}
template <class T>
typename fftw_api<T>::plan plane_plan(int n, int sy, T* r, std::complex<T>* c, bool forward) {
  using api = fftw_api<T>;
  auto p = shipped_wisdom<T>()
               ? api::plan_plane(n, sy, r, c, forward, FFTW_MEASURE | FFTW_WISDOM_ONLY)
               : nullptr;
  return p ? p : api::plan_plane(n, sy, r, c, forward, FFTW_ESTIMATE);
}
// The z-column plans of the vector potential (a spectrum row's columns), the same way: shipped
// FFTW_MEASURE wisdom (1.5x faster than FFTW_ESTIMATE's at 64^3), else FFTW_ESTIMATE.
template <class T>
typename fftw_api<T>::plan column_plan(int n, int count, int stride, std::complex<T>* a, int sign) {
  using api = fftw_api<T>;
  auto p = shipped_wisdom<T>()
               ? api::plan_columns(n, count, stride, a, sign, FFTW_MEASURE | FFTW_WISDOM_ONLY)
               : nullptr;
  return p ? p : api::plan_columns(n, count, stride, a, sign, FFTW_ESTIMATE);
}

}  // namespace ff
