// The OpenMP colored scatter and the marker sort: bitwise the same for any thread count, the
// same sum as the serial spreading, and buckets of one color that never share a node.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cstring>
#include <numeric>
#include <random>
#include <set>

#include "solver/step/scatter.hpp"

namespace {

struct cloud {
  std::vector<double> x, y, z, f[3];
  void add(double a, double b, double c, std::mt19937& r) {
    std::uniform_real_distribution<double> d(-1, 1);
    x.push_back(a), y.push_back(b), z.push_back(c);
    for (auto& v : f) v.push_back(d(r));
  }
};

// Points anywhere (every slab), or all inside one slab (one bucket column), with collisions.
cloud make_cloud(int n, bool one_slab, std::mt19937& r) {
  std::uniform_real_distribution<double> u(0, 1), s(0.40, 0.40 + 3.9 / n);
  cloud c;
  for (int i = 0; i < 3000; ++i) c.add(u(r), u(r), one_slab ? s(r) : u(r), r);
  for (int i = 0; i < 200; ++i) c.add(0.5, 0.25, one_slab ? 0.41 : 0.99, r);  // one node
  return c;
}

// Sorts the cloud by bucket like the solver, then spreads it with nt threads.
ff::vec_field<double> spread_with(int n, const cloud& c, int nt, bool simd, bool y_blocks) {
  const ff::scatter_buckets bk(n, y_blocks);
  ff::marker_sort ms;
  const int P = int(c.x.size());
  ms.resize(P, bk, 1);
  const double h = 1.0 / n;
  for (int p = 0; p < P; ++p) ms.key[p] = bk.key(c.y[p], c.z[p], h);
  ms.sort_serial(bk);
  cloud s = c;
  for (int p = 0; p < P; ++p) {
    const int m = ms.slot[p];
    s.x[m] = c.x[p], s.y[m] = c.y[p], s.z[m] = c.z[p];
    for (int k = 0; k < 3; ++k) s.f[k][m] = c.f[k][p];
  }
  ff::vec_field<double> F(ff::make_shape<double>(n));
  const double* f[3] = {s.f[0].data(), s.f[1].data(), s.f[2].data()};
  const ff::point_view<double> X{s.x.data(), s.y.data(), s.z.data(), P};
  std::vector<std::vector<int>> order;  // 4: largest first; 3: index order; 2: both ends
  ff::largest_first(bk, ms, order);
  ff::bucket_ends ends;
#pragma omp parallel num_threads(nt)
  ff::colored_spread(simd, ff::kernel_kind::cosine, X, f, nt % 2 || nt == 2 ? bk.colors : order, ms,
                     h, 1.0, ff::view(F), nt == 2 ? &ends : nullptr);
  return F;
}

bool bitwise_equal(const ff::vec_field<double>& a, const ff::vec_field<double>& b) {
  for (int s = 0; s < 3; ++s)
    if (std::memcmp(a.c[s].data(), b.c[s].data(), a.c[s].size() * sizeof(double)) != 0)
      return false;
  return true;
}

TEST(ColoredScatter, BitwiseSameForOneToFourThreads) {
  std::mt19937 r(11);
  for (bool one_slab : {false, true})
    for (bool y_blocks : {false, true})
      for (bool simd : {false, true}) {
        const int n = 32;
        const cloud c = make_cloud(n, one_slab, r);
        const auto F1 = spread_with(n, c, 1, simd, y_blocks);
        double norm = 0;
        for (double v : F1.c[0]) norm += std::abs(v);
        ASSERT_GT(norm, 0);
        for (int nt = 2; nt <= 4; ++nt)
          EXPECT_TRUE(bitwise_equal(F1, spread_with(n, c, nt, simd, y_blocks)))
              << "threads " << nt << " one_slab " << one_slab << " y_blocks " << y_blocks;
      }
}

// The colored order only reorders the additions: the serial ref::spread of the unsorted cloud
// agrees to round-off (per node: 64 eps times the sum of the magnitudes of its terms).
TEST(ColoredScatter, SameSumAsSerialSpreading) {
  std::mt19937 r(5);
  const int n = 24;
  const cloud c = make_cloud(n, false, r);
  const auto F = spread_with(n, c, 3, true, true);
  ff::vec_field<double> S(ff::make_shape<double>(n)), A(ff::make_shape<double>(n));
  const double* f[3] = {c.f[0].data(), c.f[1].data(), c.f[2].data()};
  std::vector<double> af[3];
  for (int k = 0; k < 3; ++k)
    for (double v : c.f[k]) af[k].push_back(std::abs(v));
  const double* fa[3] = {af[0].data(), af[1].data(), af[2].data()};
  const ff::point_view<double> X{c.x.data(), c.y.data(), c.z.data(), int(c.x.size())};
  ff::ref::spread(ff::kernel_kind::cosine, X, f, 1.0 / n, 1.0, ff::view(S));
  ff::ref::spread(ff::kernel_kind::cosine, X, fa, 1.0 / n, 1.0, ff::view(A));  // |terms|
  for (int s = 0; s < 3; ++s)
    for (size_t q = 0; q < S.c[s].size(); ++q)
      ASSERT_NEAR(F.c[s][q], S.c[s][q], 64 * 2.3e-16 * A.c[s][q] + 1e-300) << q;
}

// Buckets of one color write disjoint planes or disjoint rows: a delta box reaches K-1 .. K+2.
TEST(ColoredScatter, BucketsOfOneColorNeverShareANode) {
  for (int n : {8, 10, 12, 16, 18, 24, 32, 64, 96, 128})
    for (bool y_blocks : {false, true}) {
      const ff::scatter_buckets bk(n, y_blocks);
      // The planes and rows each bucket's points can write.
      std::vector<std::set<int>> zs(bk.count()), ys(bk.count());
      for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j) {
          const int r = bk.rank[size_t(k) * n + j];
          const int b = int(std::upper_bound(bk.first_rank.begin(), bk.first_rank.end(), r) -
                            bk.first_rank.begin()) -
                        1;
          for (int d = -1; d <= 2; ++d)
            zs[b].insert((k + d + n) % n), ys[b].insert((j + d + n) % n);
        }
      for (const auto& color : bk.colors)
        for (size_t a = 0; a < color.size(); ++a)
          for (size_t b = a + 1; b < color.size(); ++b) {
            const int p = color[a], q = color[b];
            bool zdis = true, ydis = true;
            for (int v : zs[p]) zdis = zdis && !zs[q].count(v);
            for (int v : ys[p]) ydis = ydis && !ys[q].count(v);
            EXPECT_TRUE(zdis || ydis) << "n " << n << " buckets " << p << ", " << q;
          }
      // Every cell has one rank: the ranks are a permutation.
      std::vector<int> ranks = bk.rank;
      std::sort(ranks.begin(), ranks.end());
      for (size_t i = 0; i < ranks.size(); ++i) ASSERT_EQ(ranks[i], int(i));
    }
}

// The team sort equals std::stable_sort by key, for any team.
TEST(MarkerSort, TeamSortIsTheStableSort) {
  const int n = 16;
  const ff::scatter_buckets bk(n, true);
  std::mt19937 r(3);
  std::uniform_int_distribution<int> cell(0, n * n - 1);
  const int P = 5000;
  std::vector<int> key(P);
  for (int& k : key) k = bk.rank[cell(r)];
  std::vector<int> order(P);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key[a] < key[b]; });
  ff::marker_sort ms;  // one sort reused by teams of every size, as the solver may
  ms.resize(P, bk, 4);
  ms.key = key;
  for (int nt : {4, 1, 3, 2, 4}) {
#pragma omp parallel num_threads(nt)
    {
      const int t = omp_get_thread_num(), team = omp_get_num_threads();
      const auto [p0, p1] = ff::share(P, t, team);
      ms.count(t, p0, p1);
#pragma omp barrier
#pragma omp single
      ms.prefix(bk, team);
      ms.place(t, p0, p1);
    }
    for (int m = 0; m < P; ++m) ASSERT_EQ(ms.point[m], order[m]) << "threads " << nt;
    for (int b = 0; b < bk.count(); ++b)  // bucket b holds the keys of its cells
      for (int m = ms.begin[b]; m < ms.begin[b + 1]; ++m)
        ASSERT_TRUE(key[ms.point[m]] >= bk.first_rank[b] &&
                    key[ms.point[m]] < bk.first_rank[b + 1]);
  }
}

}  // namespace
