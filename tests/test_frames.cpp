// The frames of the paper's figures: the .npy files hold the solver's own values at the
// documented places, and NumPy (an independent reader) loads them with the right shape.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "solver/output/frames.hpp"

namespace {
namespace fs = std::filesystem;

struct npy {
  std::string header;
  std::vector<double> data;
};

npy read_npy(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_GE(bytes.size(), 10u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  const size_t len = (unsigned char)bytes[8] | (size_t((unsigned char)bytes[9]) << 8);
  EXPECT_EQ((10 + len) % 64, 0u);  // the data start aligned, as the format asks
  npy r;
  r.header = bytes.substr(10, len);
  r.data.resize((bytes.size() - 10 - len) / sizeof(double));
  std::memcpy(r.data.data(), bytes.data() + 10 + len, r.data.size() * sizeof(double));
  return r;
}

TEST(Frames, PlanesAndFibersHoldTheSolversValues) {
  const int n = 16;
  ff::torus_spec t;
  t.minor_radius = std::sqrt(2.0) * t.n * t.major_radius / t.m;
  const auto init = ff::build_torus(t, n);
  ff::step_config cfg;
  cfg.n = n, cfg.dt = ff::scene::paper_dt(n), cfg.beta = cfg.dt;
  ff::ib_solver<double> s(cfg, init);
  for (int i = 0; i < 3; ++i) ASSERT_GE(s.step(), 0);
  const fs::path dir = fs::temp_directory_path() / "ff_test_frames";
  fs::create_directories(dir);
  ff::write_planes(dir / "p.npy", s);
  const auto groups = ff::write_fiber_points(dir / "f.npy", s);

  const npy p = read_npy(dir / "p.npy");
  EXPECT_NE(p.header.find("'descr': '<f8'"), std::string::npos);
  EXPECT_NE(p.header.find("'shape': (3, 4, 16, 16, )"), std::string::npos);
  ASSERT_EQ(p.data.size(), size_t(3 * 4 * n * n));
  const ff::grid_shape& g = s.shape();
  const int c = n / 2;
  std::vector<double> all(4 * g.size());  // the state's planes as read_plane gives them
  for (int f = 0; f < 4; ++f)
    for (int k = 0; k < n; ++k) s.read_plane(f, k, all.data() + f * g.size() + k * g.sz);
  double umax = 0;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      for (int f = 0; f < 4; ++f) {
        const auto at = [&](int plane) { return p.data[((plane * 4 + f) * n + a) * n + b]; };
        const double* v = all.data() + f * g.size();
        EXPECT_EQ(at(0), v[g.at(b, a, c)]);  // z = c: [y][x]
        EXPECT_EQ(at(1), v[g.at(b, c, a)]);  // y = c: [z][x]
        EXPECT_EQ(at(2), v[g.at(c, b, a)]);  // x = c: [z][y]
        if (f < 3) umax = std::max(umax, std::abs(at(0)));
      }
  EXPECT_GT(umax, 0.0);  // the torus is moving: the values compared are not all zero

  const npy fp = read_npy(dir / "f.npy");
  int points = 0;
  for (const auto& gr : groups)
    points += gr["fibers"].get<int>() * gr["points_per_fiber"].get<int>();
  ASSERT_EQ(fp.data.size(), size_t(3 * points));
  const auto& fg = s.fibers()[1];  // the second group's point k = 5 of fiber l = 2
  const int q =
      groups[0]["fibers"].get<int>() * groups[0]["points_per_fiber"].get<int>() + 5 * fg.X.nf + 2;
  const size_t m = size_t(5) * fg.X.ld + 2;
  EXPECT_EQ(fp.data[q], fg.X.x[m]);
  EXPECT_EQ(fp.data[points + q], fg.X.y[m]);
  EXPECT_EQ(fp.data[2 * points + q], fg.X.z[m]);

  // NumPy reads both files with the shapes written (skipped where NumPy is missing).
  const std::string py = "/usr/bin/python3";
  if (fs::exists(py) && std::system((py + " -c 'import numpy' 2>/dev/null").c_str()) == 0) {
    const std::string ref = std::to_string(p.data[((1 * 4 + 3) * n + 2) * n + 5]);
    const std::string cmd = py + " -c \"import numpy as np; a = np.load('" +
                            (dir / "p.npy").string() + "'); b = np.load('" +
                            (dir / "f.npy").string() + "'); assert a.shape == (3, 4, 16, 16); " +
                            "assert b.shape == (3, " + std::to_string(points) + "); " +
                            "assert np.isclose(a[1, 3, 2, 5], " + ref + ", rtol=1e-5)\"";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }
  fs::remove_all(dir);
}

}  // namespace
