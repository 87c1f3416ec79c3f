// FFTW's double and float APIs behind one name, for 2D real transforms of z-planes.
#pragma once
#include <fftw3.h>

#include <complex>
#include <mutex>

namespace ff {

// FFTW's planner is not thread-safe: every plan is made under this lock.
inline std::mutex& fftw_planner_mutex() {
  static std::mutex m;
  return m;
}

template <class T>
struct fftw_api;

template <>
struct fftw_api<double> {
  using plan = fftw_plan;
  using cpx = fftw_complex;
  // A 2D r2c (sign -1) or c2r (+1) transform of one n x n plane with real row stride sy.
  static plan plan_plane(int n, int sy, double* r, std::complex<double>* c, bool forward,
                         unsigned flags) {
    int dims[2] = {n, n}, rem[2] = {n, sy}, cem[2] = {n, n / 2 + 1};
    auto* cc = reinterpret_cast<cpx*>(c);
    return forward ? fftw_plan_many_dft_r2c(2, dims, 1, r, rem, 1, 0, cc, cem, 1, 0, flags)
                   : fftw_plan_many_dft_c2r(2, dims, 1, cc, cem, 1, 0, r, rem, 1, 0, flags);
  }
  static void r2c(plan p, double* r, std::complex<double>* c) {
    fftw_execute_dft_r2c(p, r, reinterpret_cast<cpx*>(c));
  }
  static void c2r(plan p, std::complex<double>* c, double* r) {
    fftw_execute_dft_c2r(p, reinterpret_cast<cpx*>(c), r);
  }
  static void destroy(plan p) { fftw_destroy_plan(p); }
};

template <>
struct fftw_api<float> {
  using plan = fftwf_plan;
  using cpx = fftwf_complex;
  static plan plan_plane(int n, int sy, float* r, std::complex<float>* c, bool forward,
                         unsigned flags) {
    int dims[2] = {n, n}, rem[2] = {n, sy}, cem[2] = {n, n / 2 + 1};
    auto* cc = reinterpret_cast<cpx*>(c);
    return forward ? fftwf_plan_many_dft_r2c(2, dims, 1, r, rem, 1, 0, cc, cem, 1, 0, flags)
                   : fftwf_plan_many_dft_c2r(2, dims, 1, cc, cem, 1, 0, r, rem, 1, 0, flags);
  }
  static void r2c(plan p, float* r, std::complex<float>* c) {
    fftwf_execute_dft_r2c(p, r, reinterpret_cast<cpx*>(c));
  }
  static void c2r(plan p, std::complex<float>* c, float* r) {
    fftwf_execute_dft_c2r(p, reinterpret_cast<cpx*>(c), r);
  }
  static void destroy(plan p) { fftwf_destroy_plan(p); }
};

}  // namespace ff
