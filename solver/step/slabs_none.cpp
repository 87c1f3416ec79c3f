// One process (no MPI in the build, or the library and the Python module): no ranks, nothing
// to exchange. The program built with MPI links solver/step/slabs.cpp in its place.
#include <complex>

#include "solver/step/slabs.hpp"

namespace ff {

slabs* slabs::world() { return nullptr; }
void slabs::set_lattice(int n) { n_ = n; }
template <class T>
void slabs::transpose(const grid_shape&, T* const*, int, bool, int) {}
template <class T>
void slabs::transpose_spectrum(std::complex<T>*, int, int, index_t, bool) {}
template <class T>
void slabs::ghosts(const grid_shape&, T* const*, int, int, int) {}
template <class T>
void slabs::gather_planes(const grid_shape&, T* const*, int) {}
template <class T>
void slabs::gather_markers(T* const*, int, const std::vector<int>&) {}
template <class T>
void slabs::send_rows(int, T* const*, int, index_t, int, int, int, int) {}
template <class T>
void slabs::recv_rows(int, T* const*, int, index_t, int, int, int) {}
void slabs::wait_sends() {}
void slabs::gather_plane_values(std::vector<double>&) {}
bool slabs::any(bool mine) { return mine; }
template <class T>
struct mpi_fft3d<T>::impl {};
template <class T>
mpi_fft3d<T>::mpi_fft3d(int, int) {}
template <class T>
mpi_fft3d<T>::~mpi_fft3d() {}
template <class T>
double mpi_fft3d<T>::seconds() {
  return 0;
}
template class mpi_fft3d<float>;
template class mpi_fft3d<double>;
void slabs::abort(int) {}
FF_SLABS_INSTANTIATE(float)
FF_SLABS_INSTANTIATE(double)

bool io_root() { return true; }

}  // namespace ff
