// The streamed schedule against the phases one: the same state bit for bit (velocity, pressure,
// fiber positions, the diagnostics) on the torus, both precisions, one and two threads, grids 32
// and 48 (not a power of two), with the lattice in memory and in files (the smallest ring).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "solver/ranks/ib_solver.hpp"
#include "solver/store/central_memory.hpp"

namespace {

std::vector<ff::group_init> torus(int n) {
  ff::torus_spec t;
  t.minor_radius = std::sqrt(2.0) * t.n * t.major_radius / t.m;
  return ff::build_torus(t, n);
}

template <class T>
void expect_same_state(ff::ib_solver<T>& a, ff::ib_solver<T>& b, const std::string& what) {
  const ff::grid_shape& g = a.shape();
  std::vector<T> pa(g.sz), pb(g.sz);
  double umax = 0;
  for (int c = 0; c < 4; ++c)
    for (int k = 0; k < g.n; ++k) {
      a.read_plane(c, k, pa.data()), b.read_plane(c, k, pb.data());
      for (int j = 0; j < g.n; ++j) {
        ASSERT_EQ(0, std::memcmp(pa.data() + g.sy * j, pb.data() + g.sy * j, g.n * sizeof(T)))
            << what << ": component " << c << " plane " << k << " row " << j;
        for (int i = 0; c < 3 && i < g.n; ++i)
          umax = std::max(umax, double(std::abs(pa[i + g.sy * j])));
      }
    }
  EXPECT_GT(umax, 0.05) << what;  // the torus is moving: the bits compared are not all zero
  const auto &fa = a.fibers(), &fb = b.fibers();
  for (size_t q = 0; q < fa.size(); ++q)
    for (const auto& pr :
         {std::make_pair(&fa[q].X.x, &fb[q].X.x), std::make_pair(&fa[q].X.y, &fb[q].X.y),
          std::make_pair(&fa[q].X.z, &fb[q].X.z)})
      ASSERT_EQ(0, std::memcmp(pr.first->data(), pr.second->data(), pr.first->size() * sizeof(T)))
          << what << ": fiber positions of group " << q;
  double ka, ua, kb, ub;
  a.energy(ka, ua), b.energy(kb, ub);
  EXPECT_EQ(ka, kb) << what;
  EXPECT_EQ(ua, ub) << what;
  EXPECT_EQ(a.max_divergence(), b.max_divergence()) << what;
}

template <class T>
void compare(int n, int threads, bool simd, const ff::store_options& so, int steps = 20) {
  ff::step_config cfg;
  cfg.n = n, cfg.dt = ff::scene::paper_dt(n), cfg.beta = cfg.dt, cfg.threads = threads;
  cfg.simd = simd;
  const auto init = torus(n);
  ff::ib_solver<T> a(cfg, init);
  cfg.streamed = true;
  ff::ib_solver<T> b(cfg, init, so);
  for (int i = 0; i < steps; ++i) {
    b.want(i % 7 == 0, i % 5 == 0, true);
    ASSERT_GE(a.step(), 0);
    ASSERT_GE(b.step(), 0);
  }
  expect_same_state(a, b,
                    "n " + std::to_string(n) + " threads " + std::to_string(threads) +
                        (sizeof(T) == 8 ? " double" : " float") + (simd ? "" : " ref") +
                        (so.files ? " files" : " memory"));
}

TEST(Streamed, SameStateAsPhasesInMemory) {
  for (int n : {32, 48})
    for (int t : {1, 2}) compare<double>(n, t, true, {}), compare<float>(n, t, true, {});
}

TEST(Streamed, SameStateAsPhasesWithTheReferenceKernels) { compare<double>(32, 2, false, {}, 8); }

// The file store with rings of b = 8 planes (the smallest), at the periodic seam of every
// array (N = 48 = 6 b: planes 47 and 0 in slots 7 and 0).
TEST(Streamed, SameStateAsPhasesInFiles) {
  ff::store_options so;
  so.files = true, so.ring = 8;
  so.dir = std::filesystem::temp_directory_path() / "ff_test_streamed_store";
  for (int t : {1, 2}) compare<double>(48, t, true, so, 12);
  compare<float>(32, 2, true, so, 12);
  EXPECT_TRUE(std::filesystem::is_empty(so.dir));  // the files removed at the end
}

// What --central-memory counts before the run is what the run then holds (an upper bound
// within 10%), for the rings it may choose.
TEST(Streamed, CentralMemoryIsCountedBeforeTheRun) {
  for (int n : {32, 48, 64})
    for (int ring : {8, 16}) {
      if (n % ring) continue;
      ff::step_config cfg;
      cfg.n = n, cfg.dt = ff::scene::paper_dt(n), cfg.beta = cfg.dt, cfg.threads = 2;
      cfg.streamed = true;
      ff::store_options so;
      so.files = true, so.ring = ring;
      so.dir = std::filesystem::temp_directory_path() / "ff_test_streamed_central";
      ff::ib_solver<double> s(cfg, torus(n), so);
      const double have = double(s.central_bytes()),
                   said = double(ff::central_bytes(n, 8, ring, 2));
      EXPECT_LE(have, said) << n << " " << ring;
      EXPECT_GE(have, 0.9 * said) << n << " " << ring;
    }
}

// One step undone from the READ copy (the last good state of a run that blew up), and the
// state saved and restored across schedules.
TEST(Streamed, UndoAndRestoreGiveTheStateBack) {
  const int n = 32;
  ff::step_config cfg;
  cfg.n = n, cfg.dt = ff::scene::paper_dt(n), cfg.beta = cfg.dt, cfg.streamed = true;
  const auto init = torus(n);
  ff::ib_solver<double> a(cfg, init), b(cfg, init);
  for (int i = 0; i < 5; ++i) a.step(), b.step();
  ff::ib_solver<double>::state good;
  b.save_state(good, false);  // markers only: u^n stays in the READ copy
  b.step();
  b.restore_state(good);
  for (int i = 0; i < 3; ++i) a.step(), b.step();
  expect_same_state(a, b, "undo");
  ff::ib_solver<double>::state full;
  a.save_state(full);
  cfg.streamed = false;
  ff::ib_solver<double> c(cfg, init);
  c.restore_state(full);
  for (int i = 0; i < 3; ++i) a.step(), c.step();
  expect_same_state(a, c, "restored into phases");
}

}  // namespace
