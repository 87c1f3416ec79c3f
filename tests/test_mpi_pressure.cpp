// The fluid's pressure of the divergence-free pair on MPI ranks and with the implicit coupling:
// (1) the ParaView frames of 3 ranks, whose pieces share their boundary planes (a rank's piece
// ends with the next rank's first plane, a ghost plane), equal to one process's node for node,
// velocity and pressure, for divfree and divfree + implicit; (2) the pair's pressure with the
// implicit coupling (the solve's p plus the potential of the force at the solution, the
// correction's W K d included) against the paper interaction's pressure in the same moving case.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "cli_util.hpp"

namespace {

const std::string scenes = std::string(FF_SOURCE_DIR) + "/scenes/";

std::string bytes(const fs::path& p) {
  std::stringstream ss;
  ss << std::ifstream(p, std::ios::binary).rdbuf();
  return ss.str();
}

#ifdef FF_MPIEXEC
// Array `name` of a .vti file written in double (appended raw data, UInt64 byte counts), and the
// first and last plane of its extent.
std::vector<double> vti_array(const fs::path& file, const std::string& name, int& z0, int& z1) {
  const std::string b = bytes(file);
  const std::size_t ext = b.find("<Piece Extent=\"");
  int x0, x1, y0, y1;
  EXPECT_EQ(std::sscanf(b.c_str() + ext + 15, "%d %d %d %d %d %d", &x0, &x1, &y0, &y1, &z0, &z1),
            6);
  const std::size_t at = b.find("Name=\"" + name + "\"");
  const std::size_t off = std::stoul(b.substr(b.find("offset=\"", at) + 8));
  const std::size_t data = b.find("<AppendedData encoding=\"raw\">\n_") + 31 + off;
  std::uint64_t len = 0;
  std::memcpy(&len, b.data() + data, 8);
  std::vector<double> v(len / sizeof(double));
  std::memcpy(v.data(), b.data() + data + 8, len);
  return v;
}

result mpi_run(int np, const std::string& args, const fs::path& dir) {
  if (np == 0) return run(args, dir);
  const std::string cmd = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 timeout 300 " +
                          std::string(FF_MPIEXEC) + " --oversubscribe -np " + std::to_string(np) +
                          " " + FF_BINARY + " run " + args + " >" + (dir / "stdout").string() +
                          " 2>" + (dir / "stderr").string();
  const int rc = std::system(cmd.c_str());
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, bytes(dir / "stderr")};
}

// Frames 0, 2, 4 of 4 steps: every piece of every frame on 3 ranks equal to the one process's
// frame over the piece's planes.
void same_frames(const std::string& name, const std::string& args) {
  const fs::path d = scratch("mpi_pressure_" + name);
  const std::string a = args + " --steps 4 --frames 2 --threads 1 --quiet --out ";
  ASSERT_EQ(mpi_run(0, a + (d / "one").string(), d).status, 0);
  ASSERT_EQ(mpi_run(3, a + (d / "three").string(), d).status, 0);
  int compared = 0;
  for (const char* step : {"000000", "000002", "000004"})
    for (const char* field : {"velocity", "pressure"}) {
      int z0, z1;
      const std::vector<double> one =
          vti_array(d / "one" / "frames" / ("frame_" + std::string(step) + ".vti"), field, z0, z1);
      const int comps = std::string(field) == "velocity" ? 3 : 1;
      const std::size_t plane = one.size() / (z1 - z0 + 1);
      for (int r = 0; r < 3; ++r) {
        int a0, a1;
        const fs::path piece = d / "three" / "frames" /
                               ("frame_" + std::string(step) + "_p" + std::to_string(r) + ".vti");
        const std::vector<double> part = vti_array(piece, field, a0, a1);
        ASSERT_EQ(part.size(), plane * (a1 - a0 + 1)) << piece;
        for (std::size_t q = 0; q < part.size(); ++q)
          if (part[q] != one[a0 * plane + q]) {
            ADD_FAILURE() << name << " " << piece.filename() << " " << field << ": node "
                          << q / comps << " (plane " << a0 + q / plane << ") " << part[q]
                          << " vs one process " << one[a0 * plane + q];
            break;
          }
        ++compared;
      }
    }
  EXPECT_EQ(compared, 3 * 2 * 3);
}
#endif

#ifdef FF_MPIEXEC
TEST(MpiPressure, DivfreeFramesOnThreeRanksAreTheOneProcessFramesNodeForNode) {
  same_frames("divfree", scenes + "torus_tight.toml --set grid=32 --set dt=0.0005");
}
TEST(MpiPressure, DivfreeImplicitFramesOnThreeRanksAreTheOneProcessFramesNodeForNode) {
  same_frames("divfree_implicit", scenes + "torus_tight_implicit.toml --set grid=32");
}
#endif

// The pressure on the planes of frame 4, its mean taken out.
std::vector<double> pressure(const fs::path& run) {
  const std::string b = bytes(run / "frames" / "planes_000004.npy");
  std::uint16_t len = 0;  // .npy 1.0: magic (6), version (2), the header's length (2), header
  std::memcpy(&len, b.data() + 8, 2);
  const std::size_t data = 10 + len;
  std::vector<double> all((b.size() - data) / 8), p;
  std::memcpy(all.data(), b.data() + data, all.size() * 8);
  const std::size_t n2 = all.size() / 12;  // (3, 4, N, N): field 3 of each plane
  double mean = 0;
  for (int plane = 0; plane < 3; ++plane)
    for (std::size_t q = 0; q < n2; ++q) p.push_back(all[(4 * plane + 3) * n2 + q]);
  for (double v : p) mean += v / double(p.size());
  for (double& v : p) v -= mean;
  return p;
}

// The torus with the tight law at 4 times the paper's dt (implicit coupling), 4 steps at 32^3,
// once with the divergence-free pair and once with the paper's interaction, whose projection
// holds the whole load in its pressure: an independent make of the same pressure. They differ by
// 16% rms on the frame's planes (the two interactions' own difference at 32^3: the spreading
// kernels, and phi without the sweeps); the pair's pressure without the implicit correction's
// force dq ds K d (the force at X^n only) is 28% off. 20% tells them apart.
TEST(MpiPressure, DivfreeImplicitPressureIsThePaperInteractionsInAMovingCase) {
  const fs::path d = scratch("pressure_moving");
  const std::string a = scenes +
                        "torus_tight_implicit.toml --set grid=32 --steps 4 --planes 4 "
                        "--threads 2 --quiet --out ";
  ASSERT_EQ(run(a + (d / "pair").string(), d).status, 0);
  ASSERT_EQ(run(a + (d / "paper").string() + " --set interaction=paper", d).status, 0);
  const std::vector<double> pair = pressure(d / "pair"), paper = pressure(d / "paper");
  ASSERT_EQ(pair.size(), paper.size());
  double diff = 0, norm = 0;
  for (std::size_t q = 0; q < pair.size(); ++q)
    diff += (pair[q] - paper[q]) * (pair[q] - paper[q]), norm += paper[q] * paper[q];
  EXPECT_GT(norm, 0);
  EXPECT_LT(std::sqrt(diff / norm), 0.2);
}

}  // namespace
