// The fibers dealt to MPI ranks (solver/step/fiber_share.hpp): every lane batch goes to exactly
// one rank, in order, each rank a contiguous run whose points balance within one batch; a
// rank's sub-group holds exactly its fibers' points, tethers and ids.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "solver/step/fiber_share.hpp"

namespace {

ff::group_init group(int nf, int np, double base, bool tethers) {
  ff::group_init g;
  g.nf = nf, g.np = np;
  for (int k = 0; k < np; ++k)
    for (int l = 0; l < nf; ++l) {
      const double v = base + 1000.0 * l + k;  // names its fiber and point
      g.x.push_back(v), g.y.push_back(-v), g.z.push_back(2 * v);
      if (tethers)
        g.kappa.push_back(v), g.period.push_back(v), g.amp.insert(g.amp.end(), {v, v, v}),
            g.offset.insert(g.offset.end(), {v, -v, v});
    }
  for (int l = 0; l < nf; ++l) g.ids.push_back(100 + l);
  return g;
}

TEST(FiberShare, EveryBatchOnceInOrderAndBalanced) {
  const std::vector<ff::group_init> init = {group(37, 20, 0, false), group(5, 64, 1e6, true),
                                            group(70, 9, 2e6, false)};
  const int lanes = 8;
  long total = 0;
  for (const auto& g : init) total += long(g.nf) * g.np;
  for (int P : {1, 2, 3, 4, 7, 16}) {
    const ff::fiber_share sh(init, lanes, P);
    ASSERT_EQ(int(sh.of.size()), P);
    int g = 0, l = 0;  // the next fiber expected, walking the ranks' pieces in rank order
    long biggest_batch = 0;
    for (const auto& gi : init) biggest_batch = std::max<long>(biggest_batch, long(lanes) * gi.np);
    for (int r = 0; r < P; ++r) {
      long points = 0;
      for (const auto& p : sh.of[r]) {
        if (l == init[g].nf) ++g, l = 0;
        ASSERT_EQ(p.group, g) << "rank " << r;
        ASSERT_EQ(p.l0, l) << "rank " << r;
        EXPECT_EQ(p.l0 % lanes, 0);  // a batch's first lane
        EXPECT_GT(p.l1, p.l0);
        l = p.l1;
        points += long(p.l1 - p.l0) * init[p.group].np;
      }
      EXPECT_LE(std::abs(double(points) - double(total) / P), double(biggest_batch))
          << "rank " << r << " of " << P;
    }
    EXPECT_EQ(g, int(init.size()) - 1);
    EXPECT_EQ(l, init.back().nf);
  }
}

TEST(FiberShare, ASubGroupHoldsExactlyItsFibers) {
  const ff::group_init g = group(21, 6, 5e5, true);
  const ff::group_init s = ff::fiber_share::slice(g, 8, 19);
  ASSERT_EQ(s.nf, 11);
  ASSERT_EQ(s.np, 6);
  ASSERT_EQ(s.x.size(), size_t(66));
  for (int k = 0; k < 6; ++k)
    for (int l = 0; l < 11; ++l) {
      const size_t q = size_t(k) * 11 + l;
      const double v = 5e5 + 1000.0 * (l + 8) + k;
      EXPECT_EQ(s.x[q], v);
      EXPECT_EQ(s.y[q], -v);
      EXPECT_EQ(s.z[q], 2 * v);
      EXPECT_EQ(s.kappa[q], v);
      EXPECT_EQ(s.period[q], v);
      EXPECT_EQ(s.amp[3 * q + 1], v);
      EXPECT_EQ(s.offset[3 * q + 1], -v);
    }
  ASSERT_EQ(s.ids.size(), size_t(11));
  EXPECT_EQ(s.ids.front(), 108);
  EXPECT_EQ(s.ids.back(), 118);
  EXPECT_EQ(s.ds, g.ds);
  EXPECT_EQ(s.closed, g.closed);
}

}  // namespace
