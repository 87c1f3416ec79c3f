// The pressure every output writes is the fluid's, for both interactions: Laplace's law across
// a pressurized circular tube, [p] = sigma / r, the independent truth.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "solver/api/simulation.hpp"

namespace {

using ff::simulation;

// A tube of radius r along z through the periodic box: rings of np points (the linear law,
// sigma = k t, t = 1 at the start: the layer's tension is k) every dq along z, centred on
// x = y = 1/2.
std::string tube_scene(int grid, double r, double k, int np, int rings,
                       const std::string& interaction) {
  std::ostringstream os;
  os.precision(17);
  os << "scene = \"fibers\"\ngrid = " << grid << "\ninteraction = \"" << interaction << "\"\n"
     << "[fluid]\nmu = 0.1\n";
  const double dq = 1.0 / rings;
  for (int j = 0; j < rings; ++j) {
    os << "[[fibers]]\nlaw = \"linear\"\nstiffness = " << k << "\nspacing = " << dq
       << "\npoints = [";
    for (int i = 0; i < np; ++i) {
      const double th = 2 * M_PI * i / np;
      os << (i ? ", " : "") << "[" << 0.5 + r * std::cos(th) << ", " << 0.5 + r * std::sin(th)
         << ", " << (j + 0.5) * dq << "]";
    }
    os << "]\n";
  }
  return os.str();
}

// The mean pressure over the nodes within r0 of the tube's axis (inside) minus the mean over
// the nodes farther than r1 from it (outside).
double pressure_jump(simulation& s, double r0, double r1) {
  const ff::lattice_array p = s.field(3);
  const double* d = static_cast<const double*>(p.data);
  double in = 0, out = 0;
  long nin = 0, nout = 0;
  for (int k = 0; k < p.n; ++k)
    for (int j = 0; j < p.n; ++j)
      for (int i = 0; i < p.n; ++i) {
        const double rr = std::hypot(double(i) / p.n - 0.5, double(j) / p.n - 0.5);
        const double v = d[k * p.sz + j * p.sy + i];
        if (rr < r0) in += v, ++nin;
        if (rr > r1) out += v, ++nout;
      }
  return in / nin - out / nout;
}

// One step from rest at a small dt (the fluid barely moves, the load is all pressure): the
// jump is k / r within 5%, with the paper's interaction and with the divergence-free pair,
// whose solve's own p (a divergence-free lattice force) holds almost none of it.
class LaplaceLaw : public ::testing::TestWithParam<const char*> {};
INSTANTIATE_TEST_SUITE_P(Interaction, LaplaceLaw, ::testing::Values("paper", "divfree"));
TEST_P(LaplaceLaw, PressureJumpAcrossATubeIsTensionOverRadius) {
  const double r = 0.25, k = 1.0;
  simulation s = simulation::from_text(tube_scene(32, r, k, 80, 64, GetParam()), "tube.toml",
                                       {"dt=0.0001"}, {});
  s.step(1);
  const double jump = pressure_jump(s, 0.1, 0.4);
  std::printf("%s: jump / (k / r) = %.4f\n", GetParam(), jump / (k / r));
  EXPECT_NEAR(jump / (k / r), 1.0, 0.05) << "jump " << jump << ", k/r " << k / r;
}

}  // namespace
