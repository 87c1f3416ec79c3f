// The lattice over MPI ranks as z-slabs: rank r owns planes [cut[r], cut[r + 1]) (and, for the
// Poisson z-systems, rows [cut[r], cut[r + 1]) of every plane: the same cut). Each rank holds
// only its planes and their ghosts (grid_shape's slab) and its spectrum rows; these calls move
// the parts the next kernel needs, each element exactly as it is (no sum changes its order): the
// state is bitwise that of one process. Without MPI (or under one rank) world() is nullptr.
#pragma once
#include <array>
#include <complex>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "kernels/poisson.hpp"
#include "layout/grid.hpp"
#include "solver/scene/scene.hpp"
#include "solver/step/partition.hpp"

namespace ff {

class slabs {
 public:
  // The ranks of MPI_COMM_WORLD when started by mpirun with MPI built in (MPI_Init_thread on
  // first call, MPI_Finalize at exit); nullptr otherwise.
  static slabs* world();
  // Set up for an n^3 lattice. Throws input_error if some rank would get fewer than
  // min_planes() planes (every rank throws, the same message).
  void set_lattice(int n);
  // The ghost planes a slab holds: interpolation's stencils reach one plane below a rank's
  // planes and two above (D.u and G p one each side).
  static constexpr int ghosts_below = partition<double>::ghosts_below,
                       ghosts_above = partition<double>::ghosts_above;
  static int min_planes() { return ghosts_above; }  // a neighbour sends that many of its own
  // Tags: the pipeline's stages (slab_zlines.hpp), the served planes; all below 32767.
  static constexpr int tag_pipeline = 20000, tag_request = 30000, tag_plane = 30001,
                       tag_word = 30002;
  int owner(int k) const;  // the rank that owns plane k
  int rank() const { return rank_; }
  int node_ranks() const { return node_; }  // the ranks on this rank's machine
  int size() const { return size_; }
  int k0() const { return cut_[rank_]; }
  int k1() const { return cut_[rank_ + 1]; }
  const std::vector<int>& cut() const { return cut_; }

  // The spectrum of this rank's planes (planes, every row) into its rows of every plane (rows,
  // spectrum<T>::ky0 = k0()), or back: each rank's block of each plane to its rows' owner.
  template <class T>
  void transpose_spectrum(spectrum<T>& planes, spectrum<T>& rows, bool to_rows);
  // Ghost planes of nf arrays of slab shape g: [k0 - below, k0) from the rank below, [k1, k1 +
  // above) from the one above.
  template <class T>
  void ghosts(const grid_shape& g, T* const* f, int nf, int below, int above);
  // Outputs without a gather: rank 0 fetches plane k of array c from its owner (fetch_plane,
  // one plane in memory at a time) while every other rank serves its planes of the nf arrays
  // (serve_planes returns when rank 0 calls end_serving). A collective phase.
  template <class T>
  void serve_planes(const grid_shape& g, const T* const* f, int nf);
  template <class T>
  void fetch_plane(int c, int k, T* out, index_t count);
  void end_serving();
  // One value of each rank, in rank order, to every rank.
  std::vector<double> all_values(double mine);
  // Rank 0's value to every rank (from: another rank's).
  void broadcast(double& v);
  void broadcast(int& v, int from);
  void broadcast(std::string& s, int from);
  // The lowest rank where `mine` holds (size() if none): every rank's answer.
  int first_where(bool mine);
  // The fibers' traffic (marker_exchange.hpp): to[r] values to each rank r, and
  // the counts every rank sends here into from (alltoall); then the values, send's runs to
  // each rank in rank order and recv's from each (alltoallv), counted under `kind`.
  void counts(const std::vector<int>& to, std::vector<int>& from);
  template <class V>
  void alltoallv(const V* send, const std::vector<int>& to, V* recv, const std::vector<int>& from,
                 int kind);
  // count values of every rank to rank 0, in rank order (counts: every rank's count); or to
  // every rank.
  template <class V>
  void gather(const V* send, int count, V* recv, const std::vector<int>& counts);
  template <class V>
  void all_gather(const V* send, int count, V* recv, const std::vector<int>& counts);
  void max_over(int* v, int count);  // each v[i]: the largest of every rank's
  // A running checksum handed from rank to rank (a file's parts hashed in the file's order).
  void send_word(std::uint64_t v, int to);
  std::uint64_t recv_word(int from);
  // The MPI thread level is below MPI_THREAD_FUNNELED (OpenMP threads then must be 1).
  bool single_threaded() const { return single_; }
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

  std::array<double, ex_kinds> bytes{};  // sent by this rank, since the last reset
  std::array<double, ex_kinds> messages{};
  std::array<double, ex_kinds> seconds{};  // spent in each kind's calls (waits included)

 private:
  int rank_ = 0, size_ = 1, n_ = 0, node_ = 1;
  bool single_ = false;
  std::vector<int> cut_{0, 0};
};

// The instances slabs.cpp (MPI) and slabs_none.cpp (one process) both define.
#define FF_SLABS_INSTANTIATE(T)                                                        \
  template void slabs::transpose_spectrum<T>(spectrum<T>&, spectrum<T>&, bool);        \
  template void slabs::ghosts<T>(const grid_shape&, T* const*, int, int, int);         \
  template void slabs::serve_planes<T>(const grid_shape&, const T* const*, int);       \
  template void slabs::fetch_plane<T>(int, int, T*, index_t);                          \
  template void slabs::send_rows<T>(int, T* const*, int, index_t, int, int, int, int); \
  template void slabs::recv_rows<T>(int, T* const*, int, index_t, int, int, int);      \
  template void slabs::alltoallv<T>(const T*, const std::vector<int>&, T*,             \
                                    const std::vector<int>&, int);                     \
  template void slabs::gather<T>(const T*, int, T*, const std::vector<int>&);          \
  template void slabs::all_gather<T>(const T*, int, T*, const std::vector<int>&);

// n as an MPI count (an int): input_error beyond 2^31 - 1 (more ranks make each part smaller).
inline int mpi_count(std::size_t n) {
  if (n > std::size_t(std::numeric_limits<int>::max()))
    throw input_error("an MPI message of " + std::to_string(n) +
                      " values, more than 2^31 - 1: run on more ranks");
  return int(n);
}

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
