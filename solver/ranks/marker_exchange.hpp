// The fibers' traffic between MPI ranks: the owners of a point (its Newton item's rank: the
// positions X^n, the force f*, the update) and the plane owners that interpolate and spread
// it. A marker of plane index K goes to the owners of planes K-1 .. K+2 (each spreads it into
// its own planes, (48)); the owner of plane K interpolates it ((45), (54)) and sends U back.
// Owners send in fiber-major point order, ranks' points in rank order, so a plane owner's
// markers arrive in fiber-major order and its stable sort by cell gives the one process's order
// restricted to them: every node sums its terms in the same order, for any P.
#pragma once
#include <algorithm>
#include <vector>

#include "solver/ranks/slabs.hpp"
#include "solver/step/partition.hpp"

namespace ff {

template <class T>
class marker_exchange : public marker_routes<T> {
 public:
  // The routes of fm's points (fm then keeps its markers in fiber-major order: the owners'
  // order, the plane owners sort theirs).
  marker_exchange(slabs& mp, int n, fiber_markers<T>& fm) : marker_routes<T>(fm), mp_(mp), n_(n) {
    fm.drop_sort();
    sorted_.resize(0, n, 1);
    dest_.assign(std::size_t(5) * n, 0);  // per plane index: its owner, then every rank it goes to
    for (int K = 0; K < n; ++K) {
      int* d = &dest_[5 * K];
      d[0] = mp_.owner(K);
      int& nd = nd_.emplace_back(0);
      for (int e = -1; e <= 2; ++e) {
        const int r = mp_.owner(wrap(K + e, n));
        if (std::find(d + 1, d + 1 + nd, r) == d + 1 + nd) d[1 + nd++] = r;
      }
    }
  }

  // The owners' X^n (fm's markers, in fiber-major order: fiber_major()) to the plane owners,
  // sorted there by cell.
  void route(T h) override {
    fiber_markers<T>& fm = this->fm_;
    const int P = mp_.size(), np = fm.points();
    kq_.resize(np);
    to_.assign(P, 0), ret_.assign(P, 0);
    for (int q = 0; q < np; ++q) {  // each point's plane index and ranks
      const int K = ref::plane_index(fm.mk.z[q], h, n_);
      kq_[q] = K;
      const int* d = &dest_[5 * K];
      for (int e = 0; e < nd_[K]; ++e) ++to_[d[1 + e]];
      ++ret_[d[0]];
    }
    start(to_, tstart_), start(ret_, rstart_);
    send_.resize(std::size_t(3) * tstart_.back()), list_.resize(tstart_.back());
    rlist_.resize(rstart_.back());
    at_.assign(tstart_.begin(), tstart_.end() - 1), rat_.assign(rstart_.begin(), rstart_.end() - 1);
    for (int q = 0; q < np; ++q) {
      const int K = kq_[q], *d = &dest_[5 * K];
      for (int e = 0; e < nd_[K]; ++e) {
        const int i = at_[d[1 + e]]++;
        list_[i] = q;
        send_[3 * i] = fm.mk.x[q], send_[3 * i + 1] = fm.mk.y[q], send_[3 * i + 2] = fm.mk.z[q];
      }
      rlist_[rat_[d[0]]++] = q;
    }
    mp_.counts(to_, from_);
    start(from_, fstart_);
    const int L = fstart_.back();
    recv_.resize(std::size_t(3) * L);
    move(to_, from_);
    place(L, h);
  }

  marker_set<T>& markers() override { return mk_; }
  const marker_sort& sorted() const override { return sorted_; }
  int first() const override { return first_; }
  int last() const override { return last_; }
  int count() const override { return mk_.count; }
  // U of the markers interpolated here to their owners (fm's mk.u, point order).
  void return_u() override {
    const marker_set<T>& mk = mk_;
    const T* v[3] = {mk.u[0].data() + first_, mk.u[1].data() + first_, mk.u[2].data() + first_};
    T* out[3] = {this->fm_.mk.u[0].data(), this->fm_.mk.u[1].data(), this->fm_.mk.u[2].data()};
    to_owners(v, out);
  }
  // The owners' forces (fm's mk.f) to the markers they routed.
  void send_forces() override {
    const marker_set<T>& fk = this->fm_.mk;
    const T* w[3] = {fk.f[0].data(), fk.f[1].data(), fk.f[2].data()};
    T* out[3] = {mk_.f[0].data(), mk_.f[1].data(), mk_.f[2].data()};
    to_markers(w, out);
  }
  // Values of the markers interpolated here, v[c][m - first] (first <= m < last), to their
  // points' owners: out[c][q], q the owner's marker (the way U goes back). Collective.
  void to_owners(const T* const v[3], T* const out[3]) override {
    const int P = mp_.size();
    back_.assign(P, 0);
    send_.clear();
    for (int r = 0; r < P; ++r)
      for (int i = fstart_[r]; i < fstart_[r + 1]; ++i) {
        const int m = to_marker_[i];
        if (m < first_ || m >= last_) continue;
        ++back_[r];
        for (int c = 0; c < 3; ++c) send_.push_back(v[c][m - first_]);
      }
    recv_.resize(std::size_t(3) * rstart_.back());
    move(back_, ret_);
    for (std::size_t i = 0; i < rlist_.size(); ++i)
      for (int c = 0; c < 3; ++c) out[c][rlist_[i]] = recv_[3 * i + c];
  }
  // The owners' values w[c][q] to every marker here of their points: out[c][m], m < mk.count
  // (the way f* goes). Collective.
  void to_markers(const T* const w[3], T* const out[3]) override {
    send_.resize(std::size_t(3) * list_.size());
    for (std::size_t i = 0; i < list_.size(); ++i)
      for (int c = 0; c < 3; ++c) send_[3 * i + c] = w[c][list_[i]];
    recv_.resize(std::size_t(3) * fstart_.back());
    move(to_, from_);
    for (int i = 0; i < fstart_.back(); ++i)
      for (int c = 0; c < 3; ++c) out[c][to_marker_[i]] = recv_[3 * i + c];
  }

 private:
  marker_set<T> mk_;    // this rank's markers: plane index in [k0 - 2, k1 + 1], sorted by cell
  marker_sort sorted_;  // their sort
  int first_ = 0, last_ = 0;  // the markers interpolated here: plane index in [k0, k1)
  static void start(const std::vector<int>& c, std::vector<int>& s) {
    s.assign(c.size() + 1, 0);
    for (std::size_t r = 0; r < c.size(); ++r) s[r + 1] = s[r] + c[r];
  }
  // send_ (to[r] triples to each rank r) into recv_ (from[r] triples from each).
  void move(const std::vector<int>& to, const std::vector<int>& from) {
    s3_.resize(to.size()), r3_.resize(from.size());
    for (std::size_t r = 0; r < to.size(); ++r) s3_[r] = 3 * to[r], r3_[r] = 3 * from[r];
    mp_.alltoallv(send_.data(), s3_, recv_.data(), r3_, ex_markers);
  }
  // The arrived markers (recv_, in arrival order = fiber-major) counting-sorted by cell.
  void place(int L, T h) {
    mk_.count = L, mk_.padded = L;  // no padding: the kernels get exact ranges
    for (auto* a :
         {&mk_.x, &mk_.y, &mk_.z, &mk_.f[0], &mk_.f[1], &mk_.f[2], &mk_.u[0], &mk_.u[1], &mk_.u[2]})
      if (a->size() < std::size_t(L)) a->resize(L);
    if (mk_.plane.size() < std::size_t(L)) mk_.plane.resize(L);
    sorted_.key.resize(L), sorted_.slot.resize(L), sorted_.point.resize(L);
    to_marker_.resize(L);
    plane_.resize(L);
    for (int i = 0; i < L; ++i) {
      plane_[i] = ref::plane_index(recv_[3 * i + 2], h, n_);
      sorted_.key[i] = sorted_.cell(plane_[i], ref::plane_index(recv_[3 * i + 1], h, n_));
    }
    sorted_.sort_serial();
    for (int m = 0; m < L; ++m) {
      const int i = sorted_.point[m];
      mk_.x[m] = recv_[3 * i], mk_.y[m] = recv_[3 * i + 1], mk_.z[m] = recv_[3 * i + 2];
      mk_.plane[m] = plane_[i], to_marker_[i] = m;
    }
    first_ = sorted_.plane_begin(mp_.k0()), last_ = sorted_.plane_begin(mp_.k1());
  }

  slabs& mp_;
  int n_;
  std::vector<int> dest_, nd_;             // per plane index: owner, ranks (dest_[5K + 1 ..])
  std::vector<int> kq_;                    // each owned marker's plane index
  std::vector<int> to_, tstart_, list_;    // markers routed to each rank, and which
  std::vector<int> ret_, rstart_, rlist_;  // markers whose U each rank returns, and which
  std::vector<int> from_, fstart_, back_;  // markers from each rank; U sent back to each
  std::vector<int> to_marker_, plane_;     // each arrival's marker and plane index
  std::vector<T> send_, recv_;
  std::vector<int> s3_, r3_, at_, rat_;  // counts in values; the next place for each rank
};

}  // namespace ff
