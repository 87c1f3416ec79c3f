// The z-slab exchanges over MPI (solver/step/slabs.hpp; slabs_none.cpp without MPI):
// point-to-point messages of whole rows straight between the ranks' lattice arrays (no packing).
#include "solver/step/slabs.hpp"

#include <fftw3-mpi.h>
#include <mpi.h>

#include <chrono>
#include <cstdlib>
#include <stdexcept>

#include "kernels/fftw.hpp"
#include "solver/scene/scene.hpp"
#include "solver/step/markers.hpp"

namespace ff {

namespace {

// Adds the seconds of its scope to a kind's total.
struct clocked {
  double& total;
  double t0 = MPI_Wtime();
  ~clocked() { total += MPI_Wtime() - t0; }
};

std::vector<MPI_Request>& requests() {  // kept: a step's exchanges allocate nothing
  static std::vector<MPI_Request> r;
  return r;
}

bool under_mpirun() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  return false;
}

// A block of `count` runs of `len` bytes, `stride` bytes apart, at byte offset `at`.
struct block {
  std::int64_t at, count, len, stride;
};

// Send block send(r) to and receive block recv(r) from every other rank r, for each array: one
// message per run (a plane's rows, contiguous), straight from one rank's array into the other's
// (shared memory copies a large message once; a derived datatype would be packed in pieces).
template <class S, class R>
double exchange(char* const* f, int nf, int me, int size, S&& send, R&& recv) {
  std::vector<MPI_Request>& req = requests();
  req.clear();
  double sent = 0;
  for (int a = 0; a < nf; ++a)
    for (int r = 0; r < size; ++r) {
      if (r == me) continue;
      const block s = send(r), v = recv(r);
      for (std::int64_t i = 0; v.len > 0 && i < v.count; ++i)
        MPI_Irecv(f[a] + v.at + i * v.stride, int(v.len), MPI_BYTE, r, int(a * 4096 + i),
                  MPI_COMM_WORLD, &req.emplace_back());
      for (std::int64_t i = 0; s.len > 0 && i < s.count; ++i)
        MPI_Isend(f[a] + s.at + i * s.stride, int(s.len), MPI_BYTE, r, int(a * 4096 + i),
                  MPI_COMM_WORLD, &req.emplace_back());
      if (s.len > 0) sent += double(s.count) * s.len;
    }
  MPI_Waitall(int(req.size()), req.data(), MPI_STATUSES_IGNORE);
  return sent;
}

}  // namespace

slabs* slabs::world() {
  static slabs* w = []() -> slabs* {
    if (!under_mpirun()) return nullptr;
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    std::atexit([] { MPI_Finalize(); });
    static slabs s;
    MPI_Comm_rank(MPI_COMM_WORLD, &s.rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &s.size_);
    s.cut_.assign(s.size_ + 1, 0);
    return &s;
  }();
  return w;
}

void slabs::set_lattice(int n) {
  n_ = n;
  if (n / size_ < min_planes())
    throw input_error(std::to_string(size_) + " MPI ranks for a " + std::to_string(n) +
                      "^3 lattice: each rank needs at least " + std::to_string(min_planes()) +
                      " whole z-planes (at most " + std::to_string(n / min_planes()) + " ranks)");
  for (int r = 0; r <= size_; ++r) cut_[r] = r == size_ ? n : share(n, r, size_).first;
}

template <class T>
void slabs::transpose(const grid_shape& g, T* const* f, int nf, bool to_rows, int kind) {
  clocked c{seconds[kind]};
  const std::int64_t e = sizeof(T), row = g.sy * e, plane = g.sz * e;
  auto blk = [&](int planes_of, int rows_of) {
    const int k0 = cut_[planes_of], k1 = cut_[planes_of + 1], j0 = cut_[rows_of],
              j1 = cut_[rows_of + 1];
    return block{k0 * plane + j0 * row, k1 - k0, (j1 - j0) * row, plane};
  };
  auto mine = [&](int r) { return blk(rank_, r); };    // my planes, r's rows
  auto theirs = [&](int r) { return blk(r, rank_); };  // r's planes, my rows
  char* const* a = reinterpret_cast<char* const*>(f);
  const double s = to_rows ? exchange(a, nf, rank_, size_, mine, theirs)
                           : exchange(a, nf, rank_, size_, theirs, mine);

  const int planes = to_rows ? k1() - k0() : n_;  // the runs this rank sends
  bytes[kind] += s, messages[kind] += double(nf) * (to_rows ? planes * (size_ - 1) : n_ - planes);
}

template <class T>
void slabs::transpose_spectrum(std::complex<T>* c, int n, int nxc, index_t cplane, bool to_rows) {
  grid_shape g;  // a spectrum plane as rows of nxc complex values
  g.n = n, g.sy = nxc, g.sz = cplane;
  std::complex<T>* f[1] = {c};
  transpose(g, f, 1, to_rows, comm_transpose_poisson);
}

template <class T>
void slabs::ghosts(const grid_shape& g, T* const* f, int nf, int below, int above) {
  clocked c{seconds[comm_ghosts]};
  const std::int64_t plane = g.sz * std::int64_t(sizeof(T));
  const int lo = (rank_ + size_ - 1) % size_, hi = (rank_ + 1) % size_;
  auto at = [&](int k) { return std::int64_t(wrap(k, n_)) * plane; };
  std::vector<MPI_Request>& req = requests();
  req.clear();
  double sent = 0;
  for (int a = 0; a < nf; ++a) {
    char* b = reinterpret_cast<char*>(f[a]);
    auto post = [&](bool send, int k, int count, int peer, int tag) {
      if (count <= 0) return;
      req.emplace_back();
      if (send)
        MPI_Isend(b + at(k), int(count * plane), MPI_BYTE, peer, tag, MPI_COMM_WORLD, &req.back()),
            sent += double(count) * plane;
      else
        MPI_Irecv(b + at(k), int(count * plane), MPI_BYTE, peer, tag, MPI_COMM_WORLD, &req.back());
    };
    const int t = 4 * a;
    post(false, k0() - below, below, lo, t), post(false, k1(), above, hi, t + 1);
    post(true, k1() - below, below, hi, t), post(true, k0(), above, lo, t + 1);
  }
  MPI_Waitall(int(req.size()), req.data(), MPI_STATUSES_IGNORE);
  bytes[comm_ghosts] += sent, messages[comm_ghosts] += 2.0 * nf;
}

template <class T>
void slabs::gather_planes(const grid_shape& g, T* const* f, int nf) {
  clocked c{seconds[comm_gather]};
  std::vector<int> counts(size_), displs(size_);
  const std::int64_t plane = g.sz * std::int64_t(sizeof(T));
  for (int r = 0; r < size_; ++r)
    counts[r] = int((cut_[r + 1] - cut_[r]) * plane), displs[r] = int(cut_[r] * plane);
  for (int a = 0; a < nf; ++a)
    MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_BYTE, f[a], counts.data(), displs.data(), MPI_BYTE,
                   MPI_COMM_WORLD);
  bytes[comm_gather] += double(nf) * counts[rank_] * (size_ - 1);
  messages[comm_gather] += double(nf) * (size_ - 1);
}

template <class T>
void slabs::gather_markers(T* const* a, int nf, const std::vector<int>& mcut) {
  clocked c{seconds[comm_markers]};
  std::vector<int> counts(size_), displs(size_);
  for (int r = 0; r < size_; ++r)
    counts[r] = int((mcut[r + 1] - mcut[r]) * sizeof(T)), displs[r] = int(mcut[r] * sizeof(T));
  for (int i = 0; i < nf; ++i)
    MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_BYTE, a[i], counts.data(), displs.data(), MPI_BYTE,
                   MPI_COMM_WORLD);
  bytes[comm_markers] += double(nf) * counts[rank_] * (size_ - 1);
  messages[comm_markers] += double(nf) * (size_ - 1);
}

void slabs::gather_plane_values(std::vector<double>& v) {
  std::vector<int> counts(size_), displs(size_);
  for (int r = 0; r < size_; ++r) counts[r] = cut_[r + 1] - cut_[r], displs[r] = cut_[r];
  MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DOUBLE, v.data(), counts.data(), displs.data(), MPI_DOUBLE,
                 MPI_COMM_WORLD);
}

std::vector<MPI_Request>& pending() {  // the sends of send_rows
  static std::vector<MPI_Request> r;
  return r;
}
template <class T>
void slabs::send_rows(int to, T* const* planes, int np, index_t sy, int j0, int j1, int tag,
                      int kind) {
  const int len = int((j1 - j0) * sy * sizeof(T));
  for (int p = 0; p < np; ++p)
    MPI_Isend(planes[p] + j0 * sy, len, MPI_BYTE, to, tag + p, MPI_COMM_WORLD,
              &pending().emplace_back());
  bytes[kind] += double(np) * len, messages[kind] += np;
}
template <class T>
void slabs::recv_rows(int from, T* const* planes, int np, index_t sy, int j0, int j1, int tag) {
  const int len = int((j1 - j0) * sy * sizeof(T));
  MPI_Request req[16];
  for (int p = 0; p < np; ++p)
    MPI_Irecv(planes[p] + j0 * sy, len, MPI_BYTE, from, tag + p, MPI_COMM_WORLD, &req[p]);
  MPI_Waitall(np, req, MPI_STATUSES_IGNORE);
}
void slabs::wait_sends() {
  MPI_Waitall(int(pending().size()), pending().data(), MPI_STATUSES_IGNORE);
  pending().clear();
}

bool slabs::any(bool mine) {
  int in = mine, out = 0;
  MPI_Allreduce(&in, &out, 1, MPI_INT, MPI_LOR, MPI_COMM_WORLD);
  return out != 0;
}
void slabs::abort(int status) {
  if (slabs* w = world(); w && w->size() > 1) MPI_Abort(MPI_COMM_WORLD, status);
}

FF_SLABS_INSTANTIATE(float)
FF_SLABS_INSTANTIATE(double)
template void slabs::transpose<std::complex<float>>(const grid_shape&, std::complex<float>* const*,
                                                    int, bool, int);
template void slabs::transpose<std::complex<double>>(const grid_shape&,
                                                     std::complex<double>* const*, int, bool, int);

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

bool io_root() {
  const slabs* w = slabs::world();
  return !w || w->rank() == 0;
}

}  // namespace ff
