// One process (no MPI in the build, or the library and the Python module): no ranks, nothing
// to exchange. The program built with MPI links solver/ranks/slabs.cpp in its place.
#include <algorithm>
#include <complex>

#include "solver/ranks/slabs.hpp"

namespace ff {

slabs* slabs::world() { return nullptr; }
void slabs::set_lattice(int n) { n_ = n; }
int slabs::owner(int) const { return 0; }
template <class T>
void slabs::transpose_spectrum(spectrum<T>&, spectrum<T>&, bool) {}
template <class T>
void slabs::ghosts(const grid_shape&, T* const*, int, int, int) {}
template <class T>
void slabs::serve_planes(const grid_shape&, const T* const*, int) {}
template <class T>
void slabs::fetch_plane(int, int, T*, index_t) {}
void slabs::end_serving() {}
std::vector<double> slabs::all_values(double mine) { return {mine}; }
void slabs::broadcast(double&) {}
void slabs::broadcast(int&, int) {}
void slabs::broadcast(std::string&, int) {}
int slabs::first_where(bool mine) { return mine ? 0 : 1; }
void slabs::counts(const std::vector<int>& to, std::vector<int>& from) { from = to; }
template <class V>
void slabs::alltoallv(const V* send, const std::vector<int>& to, V* recv, const std::vector<int>&,
                      int) {
  std::copy(send, send + to[0], recv);
}
template <class V>
void slabs::gather(const V* send, int count, V* recv, const std::vector<int>&) {
  std::copy(send, send + count, recv);
}
template <class V>
void slabs::all_gather(const V* send, int count, V* recv, const std::vector<int>&) {
  std::copy(send, send + count, recv);
}
void slabs::max_over(int*, int) {}
void slabs::send_word(std::uint64_t, int) {}
std::uint64_t slabs::recv_word(int) { return 0; }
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
