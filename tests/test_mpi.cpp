// fiberflow under mpiexec (the z-slabs of solver/ranks/slabs.hpp): the same state_checksum as one
// process for 1 to 4 ranks, frames byte for byte, restart across rank counts, refusals, a
// blow-up and a killed rank ending the job. Each run has a timeout: a hang fails the test.
// Built only with MPI and without the sanitizers (OpenMPI's own allocations are not ours).
#ifdef FF_MPIEXEC
#include <gtest/gtest.h>

#include <vector>

#include "cli_util.hpp"
#include "layout/grid.hpp"
#include "tests/scene_text.hpp"

namespace {

const std::string torus = std::string(FF_SOURCE_DIR) + "/scenes/torus.toml";
const std::string pump = std::string(FF_SOURCE_DIR) + "/scenes/pump.toml";

// `fiberflow run args` on np ranks (np = 0: without mpiexec).
result mpi_run(int np, const std::string& args, const fs::path& dir, int timeout_s = 300,
               const std::string& sub = "run") {
  if (np == 0) return run(args, dir, sub, timeout_s);
  const std::string cmd = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 timeout " +
                          std::to_string(timeout_s) + " " + FF_MPIEXEC + " --oversubscribe -np " +
                          std::to_string(np) + " " + FF_BINARY + " " + sub + " " + args + " >" +
                          (dir / "stdout").string() + " 2>" + (dir / "stderr").string();
  const int rc = std::system(cmd.c_str());
  std::stringstream ss;
  ss << std::ifstream(dir / "stderr").rdbuf();
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, without_libevent(ss.str())};  // (mpirun's)
}

std::string checksum(const fs::path& out) { return summary(out)["state_checksum"]; }

std::string bytes(const fs::path& p) {
  std::stringstream ss;
  ss << std::ifstream(p, std::ios::binary).rdbuf();
  return ss.str();
}

// The scene's checksum after `steps` steps in one process, then on 1..4 ranks.
void same_for_any_ranks(const std::string& name, const std::string& args, int threads) {
  const fs::path d = scratch("mpi_" + name);
  const std::string a = args + " --threads " + std::to_string(threads) + " --quiet --out ";
  ASSERT_EQ(mpi_run(0, a + (d / "one").string(), d).status, 0);
  const std::string c = checksum(d / "one");
  for (int np = 1; np <= 4; ++np) {
    const fs::path out = d / ("np" + std::to_string(np));
    const result r = mpi_run(np, a + out.string(), d);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(summary(out)["ranks"], np);
    EXPECT_EQ(checksum(out), c) << name << " at " << np << " ranks";
  }
}

TEST(Mpi, TheTorusIsBitwiseTheSameOnOneToFourRanks) {
  same_for_any_ranks("torus", torus + " --set grid=48 --steps 6", 1);
}
TEST(Mpi, TheTorusInFloatWithTwoThreadsPerRankToo) {
  same_for_any_ranks("torus_float", torus + " --set grid=48 --steps 6 --precision float", 2);
}
// The pump's rings stand across the slabs (x = const), tethered, contractile.
TEST(Mpi, AFibersSceneAcrossTheSlabsIsBitwiseTheSame) {
  same_for_any_ranks("pump", pump + " --steps 8", 1);
  same_for_any_ranks("pump_float", pump + " --steps 8 --precision float", 2);
}

// The run of args (a scene and its options) in one process and on 2 and 3 ranks (or on `ranks`),
// in d: the same state checksum and diagnostics.csv byte for byte.
void same_state_and_diagnostics(const std::string& args, const fs::path& d, const char* what,
                                const std::vector<int>& ranks = {2, 3}) {
  const std::string a = args + " --threads 1 --quiet --out ";  // (the ranks share 2 cores)
  ASSERT_EQ(mpi_run(0, a + (d / "one").string(), d).status, 0);
  for (int np : ranks) {
    const fs::path out = d / ("np" + std::to_string(np));
    const result r = mpi_run(np, a + out.string(), d);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(checksum(out), checksum(d / "one")) << what << " on " << np << " ranks";
    EXPECT_EQ(bytes(out / "diagnostics.csv"), bytes(d / "one" / "diagnostics.csv")) << what;
  }
}

// The ventricle (scenes/ventricle.toml: [[sources]] with a reservoir and a windkessel solved
// with the projection, the chamber's volume and pressure): its state and its diagnostics on 2
// and 3 ranks are one process's, for both interactions (and on 3 with a body force besides), and
// with its loads against their returns' pressure (the supports on other ranks than the ports');
// and a checkpoint written mid-beat on 2 ranks restarts in one process to the uninterrupted state.
TEST(Mpi, TheVentricleIsBitwiseTheSameAndRestartsMidBeat) {
  const std::string v = std::string(FF_SOURCE_DIR) + "/scenes/ventricle.toml --set grid=32 ";
  const fs::path d = scratch("mpi_ventricle");
  for (const char* in : {"paper", "divfree"})
    same_state_and_diagnostics(v + "--set interaction=" + in + " --steps 40", d, in);
  same_state_and_diagnostics(v + "--set fluid.body_force.amplitude=[0.0,0.0,0.5] --set "
                                 "fluid.body_force.wavenumber=[1,0,0] --steps 40",
                             d, "with a body force", {3});
  same_state_and_diagnostics(
      v + "--set sources.0.reference=return --set sources.1.reference=return "
          "--steps 40",
      d, "loads against the returns");
  ASSERT_EQ(
      mpi_run(2, v + "--steps 20 --checkpoint-every 20 --quiet --out " + (d / "a").string(), d)
          .status,
      0);
  const result r = mpi_run(0,
                           "--restart " + (d / "a" / "checkpoint_20.ck").string() +
                               " --steps 20 --quiet --out " + (d / "re").string(),
                           d);
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_EQ(mpi_run(0, v + "--steps 40 --quiet --out " + (d / "whole").string(), d).status, 0);
  EXPECT_EQ(checksum(d / "re"), checksum(d / "whole"));
}

// A source that follows a fiber point (tests/scene_text.hpp: fiber 1 of 2, so another rank
// than the first may own it; the rings cross the slabs): the state and diagnostics on 2 and 3
// ranks are one process's, for both interactions; and a checkpoint restarted on 2 ranks is the
// one process's restart, its first row (the support where the checkpoint has it) and all, and
// the uninterrupted run's state.
TEST(Mpi, ASourceFollowingAFiberPointIsBitwiseTheSame) {
  const fs::path d = scratch("mpi_follow");
  const std::string f = (d / "follow.toml").string() + " --threads 1 --quiet";
  for (const char* in : {"paper", "divfree"}) {
    write(d / "follow.toml", ff::test::following_scene(in));
    same_state_and_diagnostics((d / "follow.toml").string() + " --steps 20", d, in);
  }
  ASSERT_EQ(
      mpi_run(0, f + " --steps 10 --checkpoint-every 10 --out " + (d / "a").string(), d).status, 0);
  ASSERT_EQ(mpi_run(0, f + " --steps 20 --out " + (d / "whole").string(), d).status, 0);
  for (int np : {0, 2}) {
    const std::string out = (d / ("re" + std::to_string(np))).string();
    const result r = mpi_run(np,
                             "--restart " + (d / "a" / "checkpoint_10.ck").string() +
                                 " --steps 10 --threads 1 --quiet --out " + out,
                             d);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(checksum(out), checksum(d / "whole")) << np << " ranks";
  }
  EXPECT_EQ(bytes(d / "re2" / "diagnostics.csv"), bytes(d / "re0" / "diagnostics.csv"));
}

// Open fibers with bending stiffness (an arc sheet, 16 fibers across y: each rank its share),
// on both couplings: the state and diagnostics on 2 and 3 ranks are one process's.
TEST(Mpi, BendingSheetsAreBitwiseTheSame) {
  const fs::path d = scratch("mpi_bending");
  write(d / "arc.toml", ff::test::arc_sheet(0.003, 16));
  for (const char* c : {"paper", "implicit"})
    same_state_and_diagnostics((d / "arc.toml").string() + " --steps 20 --set coupling=" + c, d, c);
}

// The divergence-free pair on slabs: M by plane transforms and transposes, the mean and the
// force sum in plane order, so the same bits for any P (at 32^3 the B-spline needs a dt below
// the paper's). Its pressure (the solve's p plus the load's potential, made at each step's end
// under MPI): the NumPy planes of Fig. 3, pressure included, byte for byte on 3 ranks.
TEST(Mpi, TheDivergenceFreePairIsBitwiseTheSameWithItsPressure) {
  const std::string tight = std::string(FF_SOURCE_DIR) + "/scenes/torus_tight.toml --set grid=32 " +
                            "--set dt=0.0005 --steps 6";
  same_for_any_ranks("divfree", tight, 1);
  same_for_any_ranks("divfree_float", tight + " --precision float", 2);
  const fs::path d = scratch("mpi_divfree_planes");
  const std::string a = tight + " --planes 3 --quiet --out ";
  ASSERT_EQ(mpi_run(0, a + (d / "one").string(), d).status, 0);
  ASSERT_EQ(mpi_run(3, a + (d / "three").string(), d).status, 0);
  int planes = 0;
  for (const auto& e : fs::directory_iterator(d / "one" / "frames"))
    if (e.path().extension() == ".npy") {
      EXPECT_EQ(bytes(e.path()), bytes(d / "three" / "frames" / e.path().filename()))
          << e.path().filename();
      ++planes;
    }
  EXPECT_GE(planes, 3);
}

// The implicit coupling on slabs: its Krylov vectors at the plane owners' markers, its inner
// products per plane index in plane order, the fibers' products (K z, the preconditioner, the
// guess) at the points' owners. At 8x the paper's dt (several products a step, the guess carried),
// double and float; and with the divergence-free pair. A checkpoint of 2 ranks (with the
// guess's corrections) restarts on 3 and on 1 to the uninterrupted state.
TEST(Mpi, TheImplicitCouplingAndThePairAreBitwiseTheSame) {
  const std::string imp =
      std::string(FF_SOURCE_DIR) + "/scenes/torus_implicit.toml --set grid=32 --set dt=0.001953125";
  same_for_any_ranks("implicit", imp + " --steps 6", 1);
  same_for_any_ranks("implicit_float", imp + " --steps 6 --precision float", 2);
  same_for_any_ranks("pair",
                     std::string(FF_SOURCE_DIR) +
                         "/scenes/torus_tight_implicit.toml --set grid=32 --set dt=0.001 "
                         "--steps 4",
                     1);
  const fs::path d = scratch("mpi_implicit_restart");
  const std::string q = " --threads 1 --quiet --out ";
  ASSERT_EQ(mpi_run(0, imp + " --steps 4" + q + (d / "whole").string(), d).status, 0);
  ASSERT_EQ(mpi_run(2, imp + " --steps 2 --checkpoint-every 2" + q + (d / "ck").string(), d).status,
            0);
  for (int np : {3, 0}) {
    const fs::path out = d / ("re" + std::to_string(np));
    const result r = mpi_run(
        np,
        "--restart " + (d / "ck" / "checkpoint_2.ck").string() + " --steps 2" + q + out.string(),
        d);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(checksum(out), checksum(d / "whole")) << np << " ranks after the restart";
  }
}

// The NumPy frames, diagnostics.csv and velocity.npy byte for byte; ParaView's frames as the
// parallel formats (.pvti, .pvtp: a piece per rank, the one process's values: next test).
TEST(Mpi, FramesAndDiagnosticsAreTheOneProcessFilesByteForByte) {
  const fs::path d = scratch("mpi_frames");
  const std::string a =
      torus + " --set grid=32 --steps 4 --frames 2 --planes 2 --save-velocity --quiet --out ";
  ASSERT_EQ(mpi_run(0, a + (d / "one").string(), d).status, 0);
  ASSERT_EQ(mpi_run(3, a + (d / "three").string(), d).status, 0);
  int files = 0, pieces = 0;
  for (const auto& e : fs::directory_iterator(d / "one" / "frames")) {
    const std::string ext = e.path().extension().string();
    fs::path twin = d / "three" / "frames" / e.path().filename();
    if (ext == ".vti" || ext == ".vtp") {  // its parallel form, and 3 pieces of it
      twin.replace_extension(".p" + ext.substr(1));
      for (int r = 0; r < 3; ++r)
        pieces += fs::exists(d / "three" / "frames" /
                             (e.path().stem().string() + "_p" + std::to_string(r) + ext));
    }
    ASSERT_TRUE(fs::exists(twin)) << twin;
    if (ext != ".vti" && ext != ".vtp" && ext != ".pvd") {
      EXPECT_EQ(bytes(e.path()), bytes(twin)) << e.path().filename();
    }
    ++files;
  }
  EXPECT_GE(files, 6);
  EXPECT_EQ(pieces, 3 * 3 * 2);  // frames 0, 2, 4: a lattice and a fibers piece per rank
  EXPECT_EQ(bytes(d / "one" / "diagnostics.csv"), bytes(d / "three" / "diagnostics.csv"));
  EXPECT_EQ(bytes(d / "one" / "velocity.npy"), bytes(d / "three" / "velocity.npy"));
}

// The VTK reader test (tests/test_vtk.cpp) on frames written by 3 ranks.
TEST(Mpi, FramesWrittenOnThreeRanksReadBackByVtk) {
  const fs::path d = scratch("mpi_vtk");
  const result r = mpi_run(3,
                           torus +
                               " --set grid=32 --set torus.amplitude=0 --steps 4 --frames 2 "
                               "--planes 4 --save-velocity --quiet --out " +
                               (d / "o").string(),
                           d);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string cmd = "/usr/bin/python3 " + std::string(FF_SOURCE_DIR) + "/tests/read_vtk.py " +
                          (d / "o").string() + " 4 3400 0.93 >" + (d / "py").string() + " 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << bytes(d / "py");
  EXPECT_NE(bytes(d / "py").find("ok"), std::string::npos) << bytes(d / "py");
}

TEST(Mpi, ACheckpointWrittenOnThreeRanksRestartsOnOneAndOnTwo) {
  const fs::path d = scratch("mpi_restart");
  const std::string base = torus + " --set grid=48 --quiet";
  ASSERT_EQ(mpi_run(0, base + " --steps 6 --out " + (d / "whole").string(), d).status, 0);
  ASSERT_EQ(
      mpi_run(3, base + " --steps 3 --checkpoint-every 3 --out " + (d / "a").string(), d).status,
      0);
  const std::string ck = (d / "a" / "checkpoint_3.ck").string();
  ASSERT_TRUE(fs::exists(ck));
  for (int np : {1, 2}) {
    const fs::path out = d / ("b" + std::to_string(np));
    const result r = mpi_run(np, "--restart " + ck + " --steps 3 --quiet --out " + out.string(), d);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(checksum(out), checksum(d / "whole")) << np << " ranks after the restart";
  }
}

// What each rank allocates for the lattice (the heap's count, not the resident size) is its
// slab: its planes and 3 ghost planes of each array (u, u^n, D.u, p; the Poisson spectrum
// lives in u^n's arrays on a rank), plus the z-line pipeline's 27 plane buffers; never the
// whole lattice. The one process's count (its own spectrum besides) is the yardstick.
TEST(Mpi, EachRankAllocatesItsSlabNotTheLattice) {
  const fs::path d = scratch("mpi_slab_bytes");
  const int n = 64;
  const std::string a = torus + " --set grid=64 --steps 1 --threads 1 --quiet --out ";
  ASSERT_EQ(mpi_run(0, a + (d / "one").string(), d).status, 0);
  const double one = summary(d / "one")["lattice_bytes_per_rank"][0];
  const double plane = double(ff::make_shape<double>(n).sz) * sizeof(double);
  EXPECT_GT(one, 8.0 * n * plane);  // u, u^n (3 each), D.u, p: the whole lattice each
  for (int np : {2, 4}) {
    const fs::path out = d / ("np" + std::to_string(np));
    ASSERT_EQ(mpi_run(np, a + out.string(), d).status, 0);
    const auto bytes = summary(out)["lattice_bytes_per_rank"];
    ASSERT_EQ(int(bytes.size()), np);
    const int planes = (n + np - 1) / np + 3;
    for (int r = 0; r < np; ++r)
      EXPECT_LE(double(bytes[r]), one * planes / n + 27 * plane) << r << " of " << np;
  }
}

// The operations a step applies, counted where they run: the same in one process and on 3
// ranks for both interactions and both couplings, and what the method says. The paper's
// coupling: two interpolations ((45), (54)), a spreading and a Poisson solve a step; the
// divergence-free pair applies M twice (to g before the sweeps; to u^{n+1}, for (54) and the
// next step's (45)), and once more in the first step (its (45) has no (54) before it). The
// implicit coupling adds per Krylov iteration a product: a spreading, a fluid solve and an
// interpolation (and the pair's two M), and its solve changes u after (54): the pair's (45)
// applies M anew each step.
TEST(Mpi, OperationsPerStepAreTheOneProcessesAndTheMethods) {
  const fs::path d = scratch("mpi_operations");
  const std::string sc = std::string(FF_SOURCE_DIR) + "/scenes/";
  const struct {
    const char* name;
    std::string args;
    bool divfree, implicit;
  } cases[] = {
      {"divfree", sc + "torus_tight.toml --set grid=32 --set dt=0.0005", true, false},
      {"paper", sc + "torus_tight.toml --set grid=32 --set dt=0.0005 --set interaction=paper",
       false, false},
      {"divfree_implicit", sc + "torus_tight_implicit.toml --set grid=32", true, true},
      {"paper_implicit", sc + "torus_tight_implicit.toml --set grid=32 --set interaction=paper",
       false, true},
  };
  for (const auto& c : cases) {
    const std::string a = c.args + " --steps 3 --threads 1 --quiet --out ";
    const fs::path one = d / (std::string(c.name) + "_1"), three = d / (std::string(c.name) + "_3");
    ASSERT_EQ(mpi_run(0, a + one.string(), d).status, 0) << c.name;
    ASSERT_EQ(mpi_run(3, a + three.string(), d).status, 0) << c.name;
    const auto ops = summary(one)["operations_per_step"];
    EXPECT_EQ(summary(three)["operations_per_step"], ops) << c.name;
    const double k = c.implicit ? summary(one)["krylov_iterations"]["mean"].get<double>() : 0.0;
    EXPECT_EQ(ops["interpolations"], 2 + k) << c.name;
    EXPECT_EQ(ops["spreadings"], 1 + k) << c.name;
    EXPECT_EQ(ops["poisson_solves"], 1 + k) << c.name;
    const double m = c.implicit ? 3 + 2 * k : 2 + 1.0 / 3;  // (3 steps)
    EXPECT_NEAR(ops["vector_potential"].get<double>(), c.divfree ? m : 0.0, 1e-12) << c.name;
    if (c.implicit) {
      EXPECT_GT(k, 0) << c.name;
    }
  }
}

// Every path as distributed as the step: each rank's heap peak (allocations, not a resident
// size) on a restart, a relaxed torus and a run with frames, against a fresh run's on as many
// ranks. A restart reads its planes one at a time and a relaxation runs on the ranks: each adds
// less than a tenth of one process's lattice (a checkpoint read whole would add 3/8 of it, a
// relaxation in one process all of it). Frames add a rank's own piece (4 fields of its planes
// and the next rank's first) and the planes frame, no more.
TEST(Mpi, EveryPathHoldsARanksPartNotTheLattice) {
  const fs::path d = scratch("mpi_paths");
  const int n = 64;
  const std::string a = " --set grid=64 --steps 2 --threads 1 --quiet --out ";
  const std::string relaxed = std::string(FF_SOURCE_DIR) + "/scenes/torus_relaxed.toml";
  ASSERT_EQ(mpi_run(0, torus + a + (d / "one").string(), d).status, 0);
  ASSERT_EQ(mpi_run(2, torus + a + (d / "fresh").string() + " --checkpoint-every 2", d).status, 0);
  ASSERT_EQ(mpi_run(2,
                    "--restart " + (d / "fresh" / "checkpoint_2.ck").string() +
                        " --steps 1 --threads 1 --quiet --out " + (d / "restart").string(),
                    d)
                .status,
            0);
  ASSERT_EQ(mpi_run(2, relaxed + a + (d / "relaxed").string(), d).status, 0);
  ASSERT_EQ(mpi_run(2, torus + a + (d / "frames").string() + " --frames 1 --planes 1", d).status,
            0);
  const double one = summary(d / "one")["lattice_bytes_per_rank"][0];
  const auto peak = [&](const char* run, int r) {
    return double(summary(d / run)["heap_peak_bytes_per_rank"][r]);
  };
  const double plane = double(n) * n * sizeof(double);
  for (int r = 0; r < 2; ++r) {
    EXPECT_LT(peak("restart", r) - peak("fresh", r), 0.1 * one) << "rank " << r;
    EXPECT_LT(peak("relaxed", r) - peak("fresh", r), 0.1 * one) << "rank " << r;
    EXPECT_LT(peak("frames", r) - peak("fresh", r),
              4 * (n / 2 + 1) * plane + 12 * plane + 0.05 * one)
        << "rank " << r;
  }
}

// The fibers' work is split: each rank owns a share of the points (its Newton items), and the
// plane owners hold the markers of their planes. At 4 ranks the torus (z in [0.3, 0.7]) lies
// in ranks 1 and 2's planes: rank 0 owns fibers whose points are all in other ranks' planes.
TEST(Mpi, EachRankOwnsAShareOfTheFibers) {
  const fs::path d = scratch("mpi_owned");
  ASSERT_EQ(
      mpi_run(4, torus + " --set grid=48 --steps 2 --quiet --out " + (d / "o").string(), d).status,
      0);
  const auto s = summary(d / "o");
  const auto owned = s["fiber_points_per_rank"], held = s["markers_per_rank"];
  const int total = s["fiber_points"];
  int sum = 0;
  for (int r = 0; r < 4; ++r) {
    sum += int(owned[r]);
    EXPECT_LT(std::abs(double(owned[r]) - total / 4.0), 0.1 * total) << "rank " << r;
  }
  EXPECT_EQ(sum, total);
  EXPECT_EQ(int(held[0]), 0);  // no torus point near rank 0's planes
  EXPECT_GT(int(owned[0]), 0);
  EXPECT_GT(int(held[1]), 0);
  EXPECT_GT(int(held[2]), 0);
  EXPECT_LT(int(held[1]), total);
}

TEST(Mpi, RefusalsAndOutputErrorsEndEveryRankInOneLine) {
  const fs::path d = scratch("mpi_refuse");
  const std::pair<int, std::string> cases[] = {
      {9, torus + " --set grid=16 --steps 2"},
      {2, torus + " --set grid=16 --steps 2 --schedule streamed"},
      {2, torus + " --set grid=16 --steps 2 --set coupling=implicit --schedule streamed"}};
  for (const auto& [np, args] : cases) {
    const result r = mpi_run(np, args + " --quiet --out " + (d / "o").string(), d, 120);
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_NE(mpi_run(9, torus + " --set grid=16 --steps 1 --out " + (d / "p").string(), d)
                .err.find("at least 2 whole z-planes"),
            std::string::npos);
  const result out = mpi_run(2, torus + " --set grid=16 --steps 2 --quiet --out /proc/ff_no", d);
  EXPECT_EQ(out.status, 4);  // an output error: every rank ends, one line
  EXPECT_EQ(std::count(out.err.begin(), out.err.end(), '\n'), 1) << out.err;
  const result zt =  // the z-lines by transposes are gone: a rank has no whole z-lines
      mpi_run(2, "--grid 16 --steps 1 --zlines transpose --out " + (d / "z.json").string(), d, 120,
              "bench-step");
  EXPECT_EQ(zt.status, 2);
  EXPECT_NE(zt.err.find("--zlines transpose is gone"), std::string::npos) << zt.err;
  EXPECT_EQ(std::count(zt.err.begin(), zt.err.end(), '\n'), 1) << zt.err;
  const result study = mpi_run(2, torus + " --out " + (d / "s").string(), d, 120, "converge");
  EXPECT_EQ(study.status, 2);
  EXPECT_EQ(std::count(study.err.begin(), study.err.end(), '\n'), 1) << study.err;
}

// 8 times the paper's dt at 32^3: the paper's coupling blows up (docs/stability).
TEST(Mpi, ABlowUpEndsEveryRankWithStatus3AndTheSummary) {
  const fs::path d = scratch("mpi_blowup");
  const std::string a = torus + " --set grid=32 --set dt=0.0078125 --steps 16 --quiet --out ";
  const result one = mpi_run(0, a + (d / "one").string(), d);
  ASSERT_EQ(one.status, 3);
  const result r = mpi_run(2, a + (d / "two").string(), d, 120);
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_EQ(summary(d / "two")["status"], "unstable");
  EXPECT_EQ(summary(d / "two")["failed_step"], summary(d / "one")["failed_step"]);
  EXPECT_EQ(checksum(d / "two"), checksum(d / "one"));  // the last good state, kept
}

TEST(Mpi, AKilledRankEndsTheJob) {
  const fs::path d = scratch("mpi_kill");
  const std::string out = (d / "killed_run").string();
  write(d / "kill.sh",
        "export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1\n"
        "timeout 120 " +
            std::string(FF_MPIEXEC) + " --oversubscribe -np 2 " + FF_BINARY + " run " + torus +
            " --set grid=64 --steps 100000 --quiet --out " + out +
            " >/dev/null 2>&1 &\npid=$!\nsleep 3\npkill -KILL -n -f '^" + FF_BINARY + " run .*" +
            out + "'\nwait $pid\necho $? > " + (d / "rc").string() + "\n");
  ASSERT_EQ(std::system(("bash " + (d / "kill.sh").string()).c_str()), 0);
  const int rc = std::stoi(bytes(d / "rc"));
  EXPECT_NE(rc, 0);
  EXPECT_NE(rc, 124) << "mpiexec was still waiting after 120 s";
}

}  // namespace
#endif
