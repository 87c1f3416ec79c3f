// The colored scatter's decomposition and the marker sort (the paper's sort by plane index K).
#pragma once
#include <algorithm>
#include <utility>
#include <vector>

#include "kernels/delta.hpp"

namespace ff {

// Thread t's share [b, e) of n items split into nt contiguous parts.
template <class I>
std::pair<I, I> share(I n, int t, int nt) {
  return {I((long long)n * t / nt), I((long long)n * (t + 1) / nt)};
}

// n lattice planes (or rows) cut into an even number of pieces at least 4 thick (one piece
// below 8). Two pieces of the same parity are then at least 4 apart, farther than a delta box
// (K-1 .. K+2) reaches: the pieces of one color never write the same node.
inline int piece_count(int n) { return n < 8 ? 1 : std::max(2, n / 4 / 2 * 2); }

// Buckets (z-slab s, y-block b) of lattice cells (plane K, row J), independent of the thread
// count. Colors: slab parity (y_blocks off: slabs only, 2 colors) or slab and block parity (4).
// Cells are ranked bucket by bucket, plane then row inside a bucket.
struct scatter_buckets {
  int n = 0, nz = 0, ny = 0;
  std::vector<int> rank;        // cell K * n + J -> its rank in the bucket-major order
  std::vector<int> first_rank;  // of each bucket s * ny + b, and the cell count at the end
  std::vector<std::vector<int>> colors;

  scatter_buckets(int n_, bool y_blocks)
      : n(n_), nz(piece_count(n_)), ny(y_blocks ? piece_count(n_) : 1), rank(size_t(n_) * n_) {
    auto bounds = [&](int c) {  // first plane (row) of each piece
      std::vector<int> b(c + 1);
      for (int i = 0; i <= c; ++i) b[i] = int((long(i) * n + c - 1) / c);
      return b;
    };
    const std::vector<int> zb = bounds(nz), yb = bounds(ny);
    colors.assign(ny > 1 ? 4 : 2, {});
    int r = 0;
    for (int s = 0; s < nz; ++s)
      for (int b = 0; b < ny; ++b) {
        first_rank.push_back(r);
        colors[s % 2 + (ny > 1 ? 2 * (b % 2) : 0)].push_back(s * ny + b);
        for (int k = zb[s]; k < zb[s + 1]; ++k)
          for (int j = yb[b]; j < yb[b + 1]; ++j) rank[size_t(k) * n + j] = r++;
      }
    first_rank.push_back(r);
  }
  int count() const { return nz * ny; }
  // The sort key of a point at height z, row coordinate y: the rank of its cell (K, J).
  template <class T>
  int key(T y, T z, T h) const {
    return key(ref::plane_index(z, h, n), ref::plane_index(y, h, n));
  }
  int key(int K, int J) const { return rank[size_t(K) * n + J]; }
};

// Counting sort of points by bucket-major cell rank: slot[p] is point p's place in the sorted
// list, point[m] the point in place m, and bucket b holds the places begin[b] <= m < begin[b+1].
// Run by a team, each thread on a contiguous share of the points: count, one prefix, place.
// The places are those of the serial stable sort (a cell's points in point order), whatever
// the team.
struct marker_sort {
  std::vector<int> key, slot, point, begin;
  std::vector<std::vector<int>> hist;  // per thread and cell: its count, then its next place
  void resize(int points, const scatter_buckets& bk, int threads) {
    key.assign(points, 0), slot.assign(points, 0), point.assign(points, 0);
    begin.assign(bk.count() + 1, 0);
    hist.assign(threads, std::vector<int>(bk.rank.size(), 0));
  }
  void count(int t, int p0, int p1) {
    std::vector<int>& h = hist[t];
    std::fill(h.begin(), h.end(), 0);
    for (int p = p0; p < p1; ++p) ++h[key[p]];
  }
  void prefix(const scatter_buckets& bk, int team) {  // one thread, after the team's counts
    int r = 0, b = 0;
    for (size_t c = 0; c < bk.rank.size(); ++c) {
      while (b < bk.count() && bk.first_rank[b] == int(c)) begin[b++] = r;
      for (int t = 0; t < team; ++t) {
        const int k = hist[t][c];
        hist[t][c] = r, r += k;
      }
    }
    while (b <= bk.count()) begin[b++] = r;
  }
  void sort_serial(const scatter_buckets& bk) {  // the same result, on one thread
    count(0, 0, int(key.size()));
    prefix(bk, 1);
    place(0, 0, int(key.size()));
  }
  void place(int t, int p0, int p1) {
    std::vector<int>& h = hist[t];
    for (int p = p0; p < p1; ++p) point[slot[p] = h[key[p]]++] = p;
  }
};

}  // namespace ff
