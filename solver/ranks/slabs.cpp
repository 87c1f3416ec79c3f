// The z-slab exchanges over MPI (solver/ranks/slabs.hpp; slabs_none.cpp without MPI):
// point-to-point messages of whole rows straight between the ranks' lattice arrays (no packing).
#include "solver/ranks/slabs.hpp"

#include <mpi.h>

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <stdexcept>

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

// An MPI count of n elements (mpi_count).
int count_of(std::int64_t n) { return mpi_count(std::size_t(std::max<std::int64_t>(n, 0))); }

// A block of `count` runs of `len` bytes, `stride` bytes apart, from byte address `at`.
struct block {
  char* at;
  std::int64_t count, len, stride;
};

// Send block send(r) to and receive block recv(r) from every other rank r: one message per run
// (a plane's rows, contiguous), straight between the ranks' buffers (shared memory copies a
// large message once; a derived datatype would be packed in pieces); tags: the run's index.
template <class S, class R>
double exchange(int me, int size, S&& send, R&& recv) {
  std::vector<MPI_Request>& req = requests();
  req.clear();
  double sent = 0;
  for (int r = 0; r < size; ++r) {
    if (r == me) continue;
    const block s = send(r), v = recv(r);
    for (std::int64_t i = 0; v.len > 0 && i < v.count; ++i)
      MPI_Irecv(v.at + i * v.stride, count_of(v.len), MPI_BYTE, r, int(i), MPI_COMM_WORLD,
                &req.emplace_back());
    for (std::int64_t i = 0; s.len > 0 && i < s.count; ++i)
      MPI_Isend(s.at + i * s.stride, count_of(s.len), MPI_BYTE, r, int(i), MPI_COMM_WORLD,
                &req.emplace_back());
    if (s.len > 0) sent += double(s.count) * s.len;
  }
  MPI_Waitall(int(req.size()), req.data(), MPI_STATUSES_IGNORE);
  return sent;
}

template <class T>
MPI_Datatype mpi_type() {
  return sizeof(T) == 8 ? MPI_DOUBLE : MPI_FLOAT;
}

}  // namespace

slabs* slabs::world() {
  static slabs* w = []() -> slabs* {
    if (!under_mpirun()) return nullptr;
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    std::atexit([] { MPI_Finalize(); });
    static slabs s;
    s.single_ = provided < MPI_THREAD_FUNNELED;  // only the main thread calls MPI
    MPI_Comm_rank(MPI_COMM_WORLD, &s.rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &s.size_);
    MPI_Comm node;
    MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
    MPI_Comm_size(node, &s.node_);
    MPI_Comm_free(&node);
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

int slabs::owner(int k) const {
  return int(std::upper_bound(cut_.begin(), cut_.end(), k) - cut_.begin()) - 1;
}

template <class T>
void slabs::transpose_spectrum(spectrum<T>& planes, spectrum<T>& rows, bool to_rows) {
  clocked c{seconds[ex_transpose_poisson]};
  const std::int64_t e = sizeof(std::complex<T>), row = planes.nxc * e;
  // My planes' rows of rank r: one run per plane (rows contiguous within a plane).
  auto mine = [&](int r) {
    return block{reinterpret_cast<char*>(planes.plane(0)) + cut_[r] * row, k1() - k0(),
                 (cut_[r + 1] - cut_[r]) * row, planes.cplane * e};
  };
  // Rank r's planes of my rows.
  auto theirs = [&](int r) {
    return block{reinterpret_cast<char*>(rows.plane(cut_[r])), cut_[r + 1] - cut_[r],
                 (k1() - k0()) * row, rows.cplane * e};
  };
  const index_t len = index_t(k1() - k0()) * planes.nxc;  // my rows of my planes: copied
  auto own = [&](int k) { return planes.plane(k - k0()) + index_t(k0()) * planes.nxc; };
  double s = 0;
  if (to_rows) {
    for (int k = k0(); k < k1(); ++k) std::copy(own(k), own(k) + len, rows.plane(k));
    s = exchange(rank_, size_, mine, theirs);
  } else {
    s = exchange(rank_, size_, theirs, mine);
    for (int k = k0(); k < k1(); ++k) std::copy(rows.plane(k), rows.plane(k) + len, own(k));
  }
  const int mine_planes = k1() - k0();
  bytes[ex_transpose_poisson] += s;
  messages[ex_transpose_poisson] +=
      to_rows ? double(mine_planes) * (size_ - 1) : double(n_ - mine_planes);
}

template <class T>
void slabs::ghosts(const grid_shape& g, T* const* f, int nf, int below, int above) {
  clocked c{seconds[ex_ghosts]};
  const std::int64_t plane = g.sz * std::int64_t(sizeof(T));
  const int lo = (rank_ + size_ - 1) % size_, hi = (rank_ + 1) % size_;
  auto at = [&](int k) { return std::int64_t(g.slot(wrap(k, n_))) * sizeof(T); };
  std::vector<MPI_Request>& req = requests();
  req.clear();
  double sent = 0;
  for (int a = 0; a < nf; ++a) {
    char* b = reinterpret_cast<char*>(f[a]);
    auto post = [&](bool send, int k, int count, int peer, int tag) {
      if (count <= 0) return;
      req.emplace_back();
      if (send)
        MPI_Isend(b + at(k), count_of(count * plane), MPI_BYTE, peer, tag, MPI_COMM_WORLD,
                  &req.back()),
            sent += double(count) * plane;
      else
        MPI_Irecv(b + at(k), count_of(count * plane), MPI_BYTE, peer, tag, MPI_COMM_WORLD,
                  &req.back());
    };
    const int t = 4 * a;
    post(false, k0() - below, below, lo, t), post(false, k1(), above, hi, t + 1);
    post(true, k1() - below, below, hi, t), post(true, k0(), above, lo, t + 1);
  }
  MPI_Waitall(int(req.size()), req.data(), MPI_STATUSES_IGNORE);
  bytes[ex_ghosts] += sent, messages[ex_ghosts] += 2.0 * nf;
}

template <class T>
void slabs::serve_planes(const grid_shape& g, const T* const* f, int nf) {
  clocked c{seconds[ex_outputs]};
  for (;;) {
    int req[2];
    MPI_Recv(req, 2, MPI_INT, 0, tag_request, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (req[0] < 0) return;
    if (req[0] >= nf || owner(req[1]) != rank_) std::abort();  // a request for no plane of mine
    MPI_Send(f[req[0]] + g.slot(req[1]), count_of(g.sz), mpi_type<T>(), 0, tag_plane,
             MPI_COMM_WORLD);
    bytes[ex_outputs] += double(g.sz) * sizeof(T), messages[ex_outputs] += 1;
  }
}
template <class T>
void slabs::fetch_plane(int c, int k, T* out, index_t count) {
  clocked t{seconds[ex_outputs]};
  const int req[2] = {c, k}, from = owner(k);
  MPI_Send(req, 2, MPI_INT, from, tag_request, MPI_COMM_WORLD);
  MPI_Recv(out, count_of(count), mpi_type<T>(), from, tag_plane, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
}
void slabs::end_serving() {
  const int req[2] = {-1, -1};
  for (int r = 1; r < size_; ++r) MPI_Send(req, 2, MPI_INT, r, tag_request, MPI_COMM_WORLD);
}
std::vector<double> slabs::all_values(double mine) {
  std::vector<double> v(size_);
  MPI_Allgather(&mine, 1, MPI_DOUBLE, v.data(), 1, MPI_DOUBLE, MPI_COMM_WORLD);
  return v;
}
void slabs::broadcast(double& v) { MPI_Bcast(&v, 1, MPI_DOUBLE, 0, MPI_COMM_WORLD); }
void slabs::broadcast(int& v, int from) { MPI_Bcast(&v, 1, MPI_INT, from, MPI_COMM_WORLD); }
void slabs::broadcast(std::string& s, int from) {
  int len = int(std::min<std::size_t>(s.size(), 4096));  // a message's line
  MPI_Bcast(&len, 1, MPI_INT, from, MPI_COMM_WORLD);
  s.resize(len);
  MPI_Bcast(s.data(), len, MPI_CHAR, from, MPI_COMM_WORLD);
}
int slabs::first_where(bool mine) {
  int in = mine ? rank_ : size_, out = size_;
  MPI_Allreduce(&in, &out, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  return out;
}

void slabs::counts(const std::vector<int>& to, std::vector<int>& from) {
  clocked c{seconds[ex_markers]};
  from.resize(size_);
  MPI_Alltoall(to.data(), 1, MPI_INT, from.data(), 1, MPI_INT, MPI_COMM_WORLD);
}
namespace {
std::vector<int>& displacements(const std::vector<int>& counts, std::vector<int>& d) {
  d.resize(counts.size());
  for (size_t r = 0, at = 0; r < counts.size(); at += counts[r], ++r) d[r] = count_of(at);
  return d;
}
}  // namespace
template <class V>
void slabs::alltoallv(const V* send, const std::vector<int>& to, V* recv,
                      const std::vector<int>& from, int kind) {
  clocked c{seconds[kind]};
  static std::vector<int> sd, rd;  // kept: a step allocates nothing
  displacements(to, sd), displacements(from, rd);
  MPI_Alltoallv(send, to.data(), sd.data(), mpi_type<V>(), recv, from.data(), rd.data(),
                mpi_type<V>(), MPI_COMM_WORLD);
  for (int r = 0; r < size_; ++r)
    if (r != rank_ && to[r] > 0) bytes[kind] += double(to[r]) * sizeof(V), messages[kind] += 1;
}
template <class V>
void slabs::gather(const V* send, int count, V* recv, const std::vector<int>& counts) {
  clocked c{seconds[ex_outputs]};
  static std::vector<int> d;
  displacements(counts, d);
  MPI_Gatherv(send, count, mpi_type<V>(), recv, counts.data(), d.data(), mpi_type<V>(), 0,
              MPI_COMM_WORLD);
  if (rank_ != 0) bytes[ex_outputs] += double(count) * sizeof(V), messages[ex_outputs] += 1;
}
template <class V>
void slabs::all_gather(const V* send, int count, V* recv, const std::vector<int>& counts) {
  clocked c{seconds[ex_outputs]};
  static std::vector<int> d;
  displacements(counts, d);
  MPI_Allgatherv(send, count, mpi_type<V>(), recv, counts.data(), d.data(), mpi_type<V>(),
                 MPI_COMM_WORLD);
  bytes[ex_outputs] += double(count) * sizeof(V) * (size_ - 1), messages[ex_outputs] += size_ - 1;
}
void slabs::send_word(std::uint64_t v, int to) {
  MPI_Send(&v, 1, MPI_UINT64_T, to, tag_word, MPI_COMM_WORLD);
}
std::uint64_t slabs::recv_word(int from) {
  std::uint64_t v = 0;
  MPI_Recv(&v, 1, MPI_UINT64_T, from, tag_word, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return v;
}
void slabs::max_over(int* v, int count) {  // a wait for the slowest rank: the markers' time
  clocked c{seconds[ex_markers]};
  MPI_Allreduce(MPI_IN_PLACE, v, count, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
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
  const int len = count_of((j1 - j0) * sy * std::int64_t(sizeof(T)));
  for (int p = 0; p < np; ++p)
    MPI_Isend(planes[p] + j0 * sy, len, MPI_BYTE, to, tag + p, MPI_COMM_WORLD,
              &pending().emplace_back());
  bytes[kind] += double(np) * len, messages[kind] += np;
}
template <class T>
void slabs::recv_rows(int from, T* const* planes, int np, index_t sy, int j0, int j1, int tag) {
  const int len = count_of((j1 - j0) * sy * std::int64_t(sizeof(T)));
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

bool io_root() {
  const slabs* w = slabs::world();
  return !w || w->rank() == 0;
}

}  // namespace ff
