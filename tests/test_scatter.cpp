// Spreading by plane owners and the marker sort: bitwise the same sums for any split of the
// planes among owners, of a plane's rows among threads, and for the streamed order (plane by
// plane, index by index); the same sum as the serial spreading to round-off.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cstring>
#include <numeric>
#include <random>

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

// Points anywhere, points at the periodic seams of z and y and a pile on one node.
cloud make_cloud(std::mt19937& r) {
  std::uniform_real_distribution<double> u(0, 1), seam(-0.06, 0.06);
  cloud c;
  auto w = [](double v) { return v - std::floor(v); };
  for (int i = 0; i < 3000; ++i) c.add(u(r), u(r), u(r), r);
  for (int i = 0; i < 600; ++i) c.add(u(r), w(seam(r)), w(seam(r)), r);
  for (int i = 0; i < 200; ++i) c.add(0.5, 0.25, 0.99, r);  // one node
  return c;
}

// The cloud sorted by cell (plane, row) as the solver sorts its markers.
struct sorted_cloud {
  cloud s;
  ff::marker_sort ms;
  std::vector<double> f[3];
  sorted_cloud(const cloud& c, int n) {
    const int P = int(c.x.size());
    ms.resize(P, n, 1);
    for (int p = 0; p < P; ++p) ms.key[p] = ms.cell_of(c.y[p], c.z[p], 1.0 / n);
    ms.sort_serial();
    s = c;
    for (int p = 0; p < P; ++p) {
      const int m = ms.slot[p];
      s.x[m] = c.x[p], s.y[m] = c.y[p], s.z[m] = c.z[p];
      for (int k = 0; k < 3; ++k) s.f[k][m] = c.f[k][p];
    }
  }
  ff::point_view<double> X() const { return {s.x.data(), s.y.data(), s.z.data(), int(s.x.size())}; }
  const double* const* forces() const {
    static thread_local const double* f[3];
    for (int k = 0; k < 3; ++k) f[k] = s.f[k].data();
    return f;
  }
};

bool bitwise_equal(const ff::vec_field<double>& a, const ff::vec_field<double>& b) {
  for (int s = 0; s < 3; ++s)
    if (std::memcmp(a.c[s].data(), b.c[s].data(), a.c[s].size() * sizeof(double)) != 0)
      return false;
  return true;
}

// Owners [bounds[t], bounds[t+1]) of planes, each on its own thread, rows [0, n).
ff::vec_field<double> by_owners(const sorted_cloud& sc, int n, const std::vector<int>& bounds,
                                bool simd) {
  ff::vec_field<double> F(ff::make_shape<double>(n));
  const int team = int(bounds.size()) - 1;
#pragma omp parallel for num_threads(team)
  for (int t = 0; t < team; ++t)
    ff::spread_planes(simd, ff::kernel_kind::cosine, sc.X(), sc.forces(), sc.ms, bounds[t],
                      bounds[t + 1], 0, n, 1.0 / n, 1.0, ff::view(F));
  return F;
}

TEST(PlaneOwners, BitwiseSameForAnySplitOfThePlanes) {
  std::mt19937 r(11);
  for (int n : {16, 24})
    for (bool simd : {false, true}) {
      const sorted_cloud sc(make_cloud(r), n);
      const auto F1 = by_owners(sc, n, {0, n}, simd);
      double norm = 0;
      for (double v : F1.c[0]) norm += std::abs(v);
      ASSERT_GT(norm, 0);
      std::vector<int> balanced;
      ff::plane_owners(sc.ms, 3, balanced);
      EXPECT_TRUE(bitwise_equal(F1, by_owners(sc, n, balanced, simd)));
      for (int trial = 0; trial < 6; ++trial) {  // random cuts, one-plane owners included
        std::vector<int> b = {0, n};
        for (int c = 0; c < 1 + trial % 4; ++c)
          b.push_back(std::uniform_int_distribution<int>(1, n - 1)(r));
        std::sort(b.begin(), b.end());
        b.erase(std::unique(b.begin(), b.end()), b.end());
        EXPECT_TRUE(bitwise_equal(F1, by_owners(sc, n, b, simd)))
            << "n " << n << " trial " << trial;
      }
    }
}

// The streamed pass's order: plane P = 0 .. n-1 in turn, each from the indices P-2 .. P+1, and
// within a plane its rows split among threads: the owners' sums, bit for bit.
TEST(PlaneOwners, StreamedOrderAndRowSplitsGiveTheSameSums) {
  std::mt19937 r(7);
  const int n = 20;
  for (bool simd : {false, true}) {
    const sorted_cloud sc(make_cloud(r), n);
    const auto F1 = by_owners(sc, n, {0, n}, simd);
    ff::vec_field<double> S(ff::make_shape<double>(n));
    for (int P = 0; P < n; ++P)
      for (const auto& rows : std::vector<std::pair<int, int>>{{0, 3}, {3, 11}, {11, 19}, {19, 20}})
        for (int K = P - 2; K <= P + 1; ++K)
          ff::spread_index(simd, ff::kernel_kind::cosine, sc.X(), sc.forces(), sc.ms, K, P, P + 1,
                           rows.first, rows.second, 1.0 / n, 1.0, ff::view(S));
    EXPECT_TRUE(bitwise_equal(F1, S)) << "simd " << simd;
  }
}

// The order only groups the additions: the serial ref::spread of the unsorted cloud agrees to
// round-off (per node: 64 eps times the sum of the magnitudes of its terms).
TEST(PlaneOwners, SameSumAsSerialSpreading) {
  std::mt19937 r(5);
  const int n = 24;
  const cloud c = make_cloud(r);
  const sorted_cloud sc(c, n);
  std::vector<int> b;
  ff::plane_owners(sc.ms, 3, b);
  const auto F = by_owners(sc, n, b, true);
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

// Owners split the planes where the markers balance, and every plane has one owner.
TEST(PlaneOwners, OwnersCoverThePlanesInOrder) {
  std::mt19937 r(9);
  const int n = 32;
  cloud c;
  std::uniform_real_distribution<double> u(0, 1), band(0.40, 0.55);
  for (int i = 0; i < 4000; ++i) c.add(u(r), u(r), band(r), r);
  const sorted_cloud sc(c, n);
  for (int team : {1, 2, 3, 5}) {
    std::vector<int> b;
    ff::plane_owners(sc.ms, team, b);
    ASSERT_EQ(int(b.size()), team + 1);
    EXPECT_EQ(b.front(), 0);
    EXPECT_EQ(b.back(), n);
    for (int t = 0; t < team; ++t) EXPECT_LE(b[t], b[t + 1]);
    if (team == 2) {  // the band's middle, not the box's
      EXPECT_GE(b[1], int(0.40 * n));
      EXPECT_LE(b[1], int(0.55 * n) + 1);
    }
  }
}

// The team sort equals std::stable_sort by cell, for any team; a plane's markers are
// contiguous, and within it a row's.
TEST(MarkerSort, TeamSortIsTheStableSortByPlaneAndRow) {
  const int n = 16;
  std::mt19937 r(3);
  std::uniform_int_distribution<int> cell(0, n * n - 1);
  const int P = 5000;
  std::vector<int> key(P);
  for (int& k : key) k = cell(r);
  std::vector<int> order(P);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key[a] < key[b]; });
  ff::marker_sort ms;  // one sort reused by teams of every size, as the solver may
  ms.resize(P, n, 4);
  ms.key = key;
  for (int nt : {4, 1, 3, 2, 4}) {
#pragma omp parallel num_threads(nt)
    {
      const int t = omp_get_thread_num(), team = omp_get_num_threads();
      const auto [p0, p1] = ff::share(P, t, team);
      ms.count(t, p0, p1);
#pragma omp barrier
#pragma omp single
      ms.prefix(team);
      ms.place(t, p0, p1);
    }
    for (int m = 0; m < P; ++m) ASSERT_EQ(ms.point[m], order[m]) << "threads " << nt;
    for (int K = 0; K < n; ++K)
      for (int J = 0; J < n; ++J)
        for (int m = ms.rows_begin(K, J); m < ms.rows_begin(K, J + 1); ++m)
          ASSERT_EQ(key[ms.point[m]], K * n + J);
  }
}

}  // namespace
