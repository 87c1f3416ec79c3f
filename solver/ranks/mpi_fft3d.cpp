// FFTW-MPI's in-place 3D r2c + c2r over the ranks (slabs.hpp's mpi_fft3d): bench-step's
// yardstick under MPI.
#include <fftw3-mpi.h>
#include <mpi.h>

#include <algorithm>
#include <chrono>

#include "kernels/fftw.hpp"
#include "solver/ranks/slabs.hpp"

namespace ff {

// FFTW-MPI's 3D yardstick, double and float.
template <class T>
struct mpi_fft3d<T>::impl {
  ptrdiff_t local = 0;
  T* a = nullptr;
  void *fwd = nullptr, *inv = nullptr;
};
#define FF_MPI_FFT(T, P)                                                                      \
  template <>                                                                                 \
  mpi_fft3d<T>::mpi_fft3d(int n, int threads) : p_(new impl) {                                \
    static const bool ready = (P##_init_threads(), P##_mpi_init(), true);                     \
    (void)ready;                                                                              \
    P##_plan_with_nthreads(threads);                                                          \
    ptrdiff_t n0 = 0, k0 = 0;                                                                 \
    const ptrdiff_t alloc = P##_mpi_local_size_3d(n, n, n / 2 + 1, MPI_COMM_WORLD, &n0, &k0); \
    p_->local = 2 * alloc;                                                                    \
    p_->a = P##_alloc_real(2 * alloc);                                                        \
    std::fill(p_->a, p_->a + 2 * alloc, T(0));                                                \
    auto* c = reinterpret_cast<P##_complex*>(p_->a);                                          \
    p_->fwd = P##_mpi_plan_dft_r2c_3d(n, n, n, p_->a, c, MPI_COMM_WORLD,                      \
                                      FFTW_MEASURE | FFTW_MPI_TRANSPOSED_OUT);                \
    p_->inv = P##_mpi_plan_dft_c2r_3d(n, n, n, c, p_->a, MPI_COMM_WORLD,                      \
                                      FFTW_MEASURE | FFTW_MPI_TRANSPOSED_IN);                 \
    P##_plan_with_nthreads(1);                                                                \
    restore_shipped_wisdom<T>();                                                              \
  }                                                                                           \
  template <>                                                                                 \
  mpi_fft3d<T>::~mpi_fft3d() {                                                                \
    P##_destroy_plan(static_cast<P##_plan>(p_->fwd));                                         \
    P##_destroy_plan(static_cast<P##_plan>(p_->inv));                                         \
    P##_free(p_->a);                                                                          \
    delete p_;                                                                                \
  }                                                                                           \
  template <>                                                                                 \
  double mpi_fft3d<T>::seconds() {                                                            \
    for (ptrdiff_t i = 0; i < p_->local; ++i) p_->a[i] = T(i % 7) - T(3);                     \
    MPI_Barrier(MPI_COMM_WORLD);                                                              \
    const auto t0 = std::chrono::steady_clock::now();                                         \
    P##_execute(static_cast<P##_plan>(p_->fwd));                                              \
    P##_execute(static_cast<P##_plan>(p_->inv));                                              \
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();      \
  }
FF_MPI_FFT(double, fftw)
FF_MPI_FFT(float, fftwf)

}  // namespace ff
