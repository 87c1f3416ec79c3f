// The paper's sort of the fiber points by plane index K, then by row J: a counting sort by
// lattice cell (K, J), plane-major. The points of plane index K are then contiguous (the
// paper's linked list of a plane), and within it the points of row J.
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

// Counting sort of points by cell K n + J: slot[p] is point p's place in the sorted list,
// point[m] the point in place m, and cell c holds the places begin[c] <= m < begin[c + 1]. Run
// by a team, each thread on a contiguous share of the points: count, one prefix, place. The
// places are those of the serial stable sort (a cell's points in point order), whatever the team.
struct marker_sort {
  int n = 0;
  std::vector<int> key, slot, point, begin;
  std::vector<std::vector<int>> hist;  // per thread and cell: its count, then its next place
  void resize(int points, int lattice, int threads) {
    n = lattice;
    const size_t cells = size_t(n) * n;
    key.assign(points, 0), slot.assign(points, 0), point.assign(points, 0);
    begin.assign(cells + 1, 0);
    hist.assign(threads, std::vector<int>(cells, 0));
  }
  int cell(int K, int J) const { return K * n + J; }
  template <class T>
  int cell_of(T y, T z, T h) const {  // the sort key of a point at row coordinate y, height z
    return cell(ref::plane_index(z, h, n), ref::plane_index(y, h, n));
  }
  // The places of plane index K's points, and of its points in rows J0 <= J < J1.
  int plane_begin(int K) const { return begin[size_t(K) * n]; }
  int plane_end(int K) const { return begin[size_t(K + 1) * n]; }
  int rows_begin(int K, int J) const { return begin[size_t(K) * n + J]; }
  void count(int t, int p0, int p1) {
    std::vector<int>& h = hist[t];
    std::fill(h.begin(), h.end(), 0);
    for (int p = p0; p < p1; ++p) ++h[key[p]];
  }
  void prefix(int team) {  // one thread, after the team's counts
    int r = 0;
    const size_t cells = size_t(n) * n;
    for (size_t c = 0; c < cells; ++c) {
      begin[c] = r;
      for (int t = 0; t < team; ++t) {
        const int k = hist[t][c];
        hist[t][c] = r, r += k;
      }
    }
    begin[cells] = r;
  }
  void place(int t, int p0, int p1) {
    std::vector<int>& h = hist[t];
    for (int p = p0; p < p1; ++p) point[slot[p] = h[key[p]]++] = p;
  }
  void sort_serial() {  // the same result, on one thread
    count(0, 0, int(key.size()));
    prefix(1);
    place(0, 0, int(key.size()));
  }
};

}  // namespace ff
