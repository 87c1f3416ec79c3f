// The lattice over MPI ranks as z-slabs: rank r owns planes [cut[r], cut[r + 1]) (and, for the
// z-lines, rows [cut[r], cut[r + 1]) of every plane: the same cut). Every rank holds the arrays
// of the whole lattice but computes only its own part; these calls move the parts the next
// kernel needs, each element exactly as it is (no sum changes its order): the state is bitwise
// that of one process. Without MPI (or under one rank) world() is nullptr and nothing here runs.
#pragma once
#include <array>
#include <complex>
#include <cstdint>
#include <string>
#include <vector>

#include "layout/grid.hpp"

namespace ff {

// What the exchanges move, for the bytes-per-phase figures.
enum comm_kind {
  comm_transpose_adi,
  comm_transpose_poisson,
  comm_ghosts,
  comm_markers,
  comm_gather,
  comm_pipeline_adi,
  comm_kinds
};
inline const char* comm_name(int kind) {
  static const char* names[] = {"transpose_adi_z", "transpose_poisson", "ghost_planes",
                                "markers",         "gather_outputs",    "pipeline_adi_z"};
  return names[kind];
}

class slabs {
 public:
  // The ranks of MPI_COMM_WORLD when started by mpirun with MPI built in (MPI_Init_thread on
  // first call, MPI_Finalize at exit); nullptr otherwise.
  static slabs* world();
  // Set up for an n^3 lattice. Throws input_error if some rank would get fewer than
  // min_planes() planes (every rank throws, the same message).
  void set_lattice(int n);
  static int min_planes() { return 2; }  // interpolation's ghosts: one plane below, two above
  int rank() const { return rank_; }
  int size() const { return size_; }
  int k0() const { return cut_[rank_]; }
  int k1() const { return cut_[rank_ + 1]; }
  const std::vector<int>& cut() const { return cut_; }

  // Planes -> rows (to_rows) or back: the blocks (planes of one rank, rows of another) of nf
  // lattice arrays of shape g (rows with their padding).
  template <class T>
  void transpose(const grid_shape& g, T* const* f, int nf, bool to_rows, int kind);
  // The same for spectrum planes: n rows of nxc modes, plane stride cplane (complex values).
  template <class T>
  void transpose_spectrum(std::complex<T>* c, int n, int nxc, index_t cplane, bool to_rows);
  // Ghost planes: [k0 - below, k0) from the rank below, [k1, k1 + above) from the one above.
  template <class T>
  void ghosts(const grid_shape& g, T* const* f, int nf, int below, int above);
  // Every rank's planes to every rank (the whole lattice everywhere: outputs).
  template <class T>
  void gather_planes(const grid_shape& g, T* const* f, int nf);
  // Markers [mcut[r], mcut[r + 1]) of each rank to every rank, nf arrays.
  template <class T>
  void gather_markers(T* const* a, int nf, const std::vector<int>& mcut);
  // Per-plane values (n of them, each rank its planes') to every rank.
  void gather_plane_values(std::vector<double>& v);
  // Rows [j0, j1) of np planes (row stride sy) to rank `to`, without waiting (wait_sends()
  // before the planes change), or from rank `from`, waiting; tags tag .. tag + np - 1.
  template <class T>
  void send_rows(int to, T* const* planes, int np, index_t sy, int j0, int j1, int tag, int kind);
  template <class T>
  void recv_rows(int from, T* const* planes, int np, index_t sy, int j0, int j1, int tag);
  void wait_sends();
  // Whether any rank says so (the same answer on every rank).
  bool any(bool mine);
  // Under mpirun with more than one rank: end every rank with this status (MPI_Abort).
  static void abort(int status);

  std::array<double, comm_kinds> bytes{};  // sent by this rank, since the last reset
  std::array<double, comm_kinds> messages{};
  std::array<double, comm_kinds> seconds{};  // spent in each kind's calls (waits included)

 private:
  int rank_ = 0, size_ = 1, n_ = 0;
  std::vector<int> cut_{0, 0};
};

// The instances slabs.cpp (MPI) and slabs_none.cpp (one process) both define.
#define FF_SLABS_INSTANTIATE(T)                                                          \
  template void slabs::transpose<T>(const grid_shape&, T* const*, int, bool, int);       \
  template void slabs::transpose_spectrum<T>(std::complex<T>*, int, int, index_t, bool); \
  template void slabs::ghosts<T>(const grid_shape&, T* const*, int, int, int);           \
  template void slabs::gather_planes<T>(const grid_shape&, T* const*, int);              \
  template void slabs::gather_markers<T>(T* const*, int, const std::vector<int>&);       \
  template void slabs::send_rows<T>(int, T* const*, int, index_t, int, int, int, int);   \
  template void slabs::recv_rows<T>(int, T* const*, int, index_t, int, int, int);

// Whether this process writes the outputs and prints (rank 0, or no MPI).
bool io_root();

// FFTW-MPI's in-place 3D r2c + c2r of an n^3 lattice over all ranks (transposed out and in, as a
// spectral solver uses them; FFTW_MEASURE plans), `threads` per rank: bench-step's yardstick
// under MPI. T is float or double.
template <class T>
class mpi_fft3d {
 public:
  mpi_fft3d(int n, int threads);
  ~mpi_fft3d();
  mpi_fft3d(const mpi_fft3d&) = delete;
  mpi_fft3d& operator=(const mpi_fft3d&) = delete;
  double seconds();  // one forward and inverse transform (collective)

 private:
  struct impl;
  impl* p_ = nullptr;
};

}  // namespace ff
