// The plane store: records of planes in files behind rings of b planes (the paper's SSD and its
// circular buffers), against the same planes kept in memory; the ring's plane mapping at the
// periodic seam; the rings that fit a central memory; the errors of a store that cannot write.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <random>

#include "layout/grid.hpp"
#include "solver/scene/scene.hpp"
#include "solver/store/central_memory.hpp"
#include "solver/store/plane_store.hpp"

namespace {
namespace fs = std::filesystem;

fs::path dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / "ff_test_store" / name;
  fs::remove_all(d);
  return d;
}

// Plane K's value i: a pattern of (array, generation, K, i) that no other plane has.
double pattern(int a, int gen, int K, int i) { return a * 1e6 + gen * 1e4 + K * 100 + i * 1e-3; }

// Random walks over the planes (windows that wrap the seam, jumps back), reading, checking and
// rewriting them: every read sees the last write of its plane, whatever the ring held.
TEST(PlaneStore, RingsAgreeWithMemoryAcrossTheSeam) {
  const int n = 24, elems = 300;
  ff::store_options so;
  so.files = true, so.ring = 8, so.dir = dir("seam");
  ff::plane_store st(so);
  const int a0 = st.add("a", elems * 8, elems * 8, n), a1 = st.add("b", elems * 8, elems * 8, n);
  std::vector<std::vector<int>> gen(2, std::vector<int>(n, 0));
  std::mt19937 r(3);
  auto fill = [&](int a, int K) {
    auto* p = static_cast<double*>(st.slot(a, K));
    for (int i = 0; i < elems; ++i) p[i] = pattern(a, gen[a][K], K, i);
    st.dirty(a, K);
  };
  for (int a : {a0, a1})
    for (int K = 0; K < n; ++K) st.claim(a, K), fill(a, K);
  for (int walk = 0; walk < 200; ++walk) {
    const int start = std::uniform_int_distribution<int>(0, n - 1)(r), len = 1 + walk % 6;
    for (int d = 0; d < len; ++d) {  // a window of len planes, maybe across K = n-1, 0
      const int K = (start + d) % n, a = (walk + d) % 2;
      st.need(a, K);
      const auto* p = static_cast<const double*>(st.slot(a, K));
      for (int i = 0; i < elems; i += 37)
        ASSERT_EQ(p[i], pattern(a, gen[a][K], K, i)) << "walk " << walk << " plane " << K;
      if (walk % 3 == 0) ++gen[a][K], fill(a, K);
      if (d + 1 < len) st.prefetch((walk + d + 1) % 2, (start + d + 1) % n);
    }
  }
  st.flush();
  std::vector<double> out(elems);
  for (int K = 0; K < n; ++K) {
    st.read(a1, K, out.data());
    EXPECT_EQ(out[5], pattern(a1, gen[a1][K], K, 5));
  }
  EXPECT_GT(st.bytes_read(), 0u);
  EXPECT_GT(st.bytes_written(), 0u);
}

TEST(PlaneStore, RingShapeMapsPlaneKToSlotKModB) {
  const ff::grid_shape g = ff::make_shape<double>(24), r = ff::ring_shape(g, 8);
  for (int k : {0, 7, 8, 23}) EXPECT_EQ(r.at(3, 5, k), g.at(3, 5, k % 8)) << k;
  EXPECT_EQ(r.size(), 8 * g.sz);
  EXPECT_EQ(ff::ring_shape(g, 24).size(), g.size());  // a ring of all the planes: the lattice
}

// A ring b must be a power of two dividing N (so that MOD b (K + N) = MOD b (K)); the
// largest that fits is taken, and a size that fits none is refused with the smallest that does.
TEST(PlaneStore, CentralMemoryChoosesTheRing) {
  EXPECT_EQ(ff::ring_for(48, 8, 2, ff::central_bytes(48, 8, 16, 2)), 16);
  EXPECT_EQ(ff::ring_for(48, 8, 2, ff::central_bytes(48, 8, 16, 2) - 1), 8);
  EXPECT_EQ(ff::ring_for(64, 8, 2, std::size_t(1) << 40), 64);
  try {
    ff::ring_for(48, 8, 2, 1024);
    FAIL();
  } catch (const ff::input_error& e) {
    EXPECT_NE(std::string(e.what()).find(ff::format_size(ff::central_bytes(48, 8, 8, 2))),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(ff::ring_for(36, 8, 2, std::size_t(1) << 40),
               ff::input_error);  // 8 does not divide 36
  EXPECT_EQ(ff::parse_size("64M"), std::size_t(64) << 20);
  EXPECT_EQ(ff::parse_size("1G"), std::size_t(1) << 30);
  EXPECT_EQ(ff::parse_size("2.5M"), std::size_t(5) << 19);
  for (std::size_t b :
       {std::size_t(123456), std::size_t(1520435), std::size_t(7654321), std::size_t(3) << 31}) {
    EXPECT_GE(ff::parse_size(ff::format_size(b)), b)
        << ff::format_size(b);  // names a size that works
    EXPECT_LE(double(ff::parse_size(ff::format_size(b))), 1.01 * double(b))
        << ff::format_size(b);  // and not much more than needed
  }
  for (const char* bad : {"", "M", "12Q", "-4M", "0", "1.2.3M", "64"})  // 64: no unit
    EXPECT_THROW(ff::parse_size(bad), ff::input_error) << bad;
}

// A directory that cannot be made, and files that cannot grow (the file size limit, as a full
// disk): output_error, with what was being written.
TEST(PlaneStore, AStoreThatCannotWriteSaysSo) {
  const fs::path d = dir("bad");
  fs::create_directories(d);
  std::ofstream(d / "file") << "x";
  ff::store_options so;
  so.files = true, so.dir = d / "file" / "sub";
  EXPECT_THROW(ff::plane_store st(so), ff::output_error);
  so.dir = d / "ok";
  rlimit old{};
  getrlimit(RLIMIT_FSIZE, &old);
  const auto handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = old;
  small.rlim_cur = 1 << 16;
  setrlimit(RLIMIT_FSIZE, &small);
  try {
    ff::plane_store st(so);
    st.add("big", 1 << 20, 1 << 20, 4);
    ADD_FAILURE() << "a 4 MiB store file under a 64 KiB limit";
  } catch (const ff::output_error& e) {
    EXPECT_NE(std::string(e.what()).find("plane store file"), std::string::npos) << e.what();
  }
  setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, handler);
}

}  // namespace
