// Errors met by one MPI rank end the job (solver/ranks/errors.hpp): on 2 ranks, each fault once on
// rank 0 and once on rank 1 where that rank meets it, the job ends within 60 s with the fault's
// status and one line, and the checkpoints written before it still restart. Faults: an output
// path blocked by a directory (a checkpoint, a VTK piece, the planes frame, summary.json), a file
// size limit on one rank (its part of a checkpoint), an address-space limit on one rank (out of
// memory), a blow-up, and signals at mpirun.
#ifdef FF_MPIEXEC
#include <gtest/gtest.h>

#include <chrono>
#include <sstream>

#include "cli_util.hpp"
#include "solver/output/checkpoint.hpp"

namespace {

const std::string torus = std::string(FF_SOURCE_DIR) + "/scenes/torus.toml";

struct ended {
  int status;
  std::string err;
  double seconds;
};

// `fiberflow run args` on 2 ranks, each started through wrap (a script given the rank in
// OMPI_COMM_WORLD_RANK; empty: none), with mpiexec's own limit of 60 s (124: still running).
ended run2(const std::string& args, const fs::path& dir, const std::string& wrap = "") {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string cmd =
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 timeout -k 5 60 " +
      std::string(FF_MPIEXEC) + " --oversubscribe -np 2 " + wrap + " " + FF_BINARY + " run " +
      args + " --threads 1 --quiet >" + (dir / "stdout").string() + " 2>" +
      (dir / "stderr").string();
  const int rc = std::system(cmd.c_str());
  std::stringstream ss;
  ss << std::ifstream(dir / "stderr").rdbuf();
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, ss.str(),
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()};
}

int lines(const std::string& s) { return int(std::count(s.begin(), s.end(), '\n')); }

void expect_end(const ended& e, int status, const std::string& says, int rank) {
  EXPECT_EQ(e.status, status) << e.err;
  EXPECT_LT(e.seconds, 60.0);
  EXPECT_EQ(lines(without_libevent(e.err)), 1) << e.err;
  EXPECT_NE(e.err.find(says), std::string::npos) << "'" << says << "' not in " << e.err;
  const bool named = e.err.find("on rank 1") != std::string::npos;
  EXPECT_EQ(named, rank == 1) << e.err;  // the rank named where it was not rank 0
}

// A directory where rank `rank`'s output must go: its run ends with status 4.
struct blocked {
  const char* name;
  const char* options;
  const char* path;  // under the run's directory
  int rank;
};

TEST(MpiFaults, AnOutputPathBlockedOnOneRankEndsTheJobWithStatus4) {
  const blocked cases[] = {
      {"checkpoint", "--checkpoint-every 2", "checkpoint_4.ck", 0},
      {"vtk piece of rank 0", "--frames 2", "frames/frame_000002_p0.vti", 0},
      {"vtk piece of rank 1", "--frames 2", "frames/frame_000002_p1.vti", 1},
      {"planes frame", "--planes 2", "frames/planes_000002.npy", 0},
      {"summary", "", "summary.json", 0},
  };
  for (const blocked& b : cases) {
    const fs::path d = scratch(std::string("mpi_fault_") + std::to_string(&b - cases));
    const fs::path out = d / "run";
    fs::create_directories(out / b.path);
    write(out / b.path / "keep", "");
    const ended e =
        run2(torus + " --set grid=32 --steps 4 " + b.options + " --out " + out.string(), d);
    SCOPED_TRACE(b.name);
    expect_end(e, 4, "while writing", b.rank);
    EXPECT_NE(e.err.find(fs::path(b.path).filename().string()), std::string::npos) << e.err;
    if (std::string(b.name) == "checkpoint") {  // the one before is whole and restarts
      EXPECT_NO_THROW(ff::verify_checkpoint(out / "checkpoint_2.ck"));
      const result r = run("--restart " + (out / "checkpoint_2.ck").string() +
                               " --steps 1 --quiet --out " + (d / "again").string(),
                           d);
      EXPECT_EQ(r.status, 0) << r.err;
    }
  }
}

// A wrapper that sets a limit on one rank only: `ulimit OPTION VALUE` (a signal for exceeding a
// file's size ignored: the write fails with EFBIG instead).
std::string limit_one_rank(const fs::path& d, int rank, const std::string& limit) {
  const fs::path w = d / ("limit_rank_" + std::to_string(rank));
  write(w, "#!/bin/bash\nif [[ ${OMPI_COMM_WORLD_RANK:-0} == " + std::to_string(rank) +
               " ]]; then trap '' XFSZ; ulimit " + limit + "; fi\nexec \"$@\"\n");
  fs::permissions(w, fs::perms::owner_all);
  return w.string();
}

TEST(MpiFaults, ARankThatCannotWriteItsPartOfACheckpointEndsTheJob) {
  for (int rank : {0, 1}) {
    const fs::path d = scratch("mpi_fsize_" + std::to_string(rank));
    // 64 KiB a file: the diagnostics fit, a 32^3 checkpoint's planes (about 1.5 MB) do not
    const ended e =
        run2(torus + " --set grid=32 --steps 3 --checkpoint-every 2 --out " + (d / "run").string(),
             d, limit_one_rank(d, rank, "-f 64"));
    SCOPED_TRACE(rank);
    expect_end(e, 4, "checkpoint_2.ck", rank);
    EXPECT_FALSE(fs::exists(d / "run" / "checkpoint_2.ck"));  // no part of a checkpoint
  }
}

TEST(MpiFaults, ARankThatCannotAllocateEndsTheJobWithStatus5) {
  for (int rank : {0, 1}) {
    const fs::path d = scratch("mpi_oom_" + std::to_string(rank));
    const ended e = run2(torus + " --set grid=256 --steps 2 --out " + (d / "run").string(), d,
                         limit_one_rank(d, rank, "-v 900000"));
    SCOPED_TRACE(rank);
    expect_end(e, 5, "out of memory", rank);
  }
}

// Every rank sees the blow-up in the reduced values: one line, status 3, said by rank 0.
TEST(MpiFaults, ABlowUpIsSaidOnceWithStatus3) {
  const fs::path d = scratch("mpi_fault_unstable");
  const ended e =
      run2(torus + " --set grid=32 --set dt=0.0078125 --steps 16 --out " + (d / "run").string(), d);
  expect_end(e, 3, "unstable: CFL number", 0);
  EXPECT_EQ(summary(d / "run")["status"], "unstable");
}

// A signal at mpirun (the child of `timeout`) after 3 s of a long run: SIGUSR1 is passed on to the
// ranks, which stop after the same step, checkpoint and say so (status 138); SIGINT and SIGTERM
// become SIGTERM to the ranks with SIGKILL a second later (mpirun's status 1): the run ends, its
// checkpoint whole.
TEST(MpiFaults, ASignalAtMpirunEndsTheRunWithACheckpoint) {
  for (const char* sig : {"USR1", "INT", "TERM"}) {
    const fs::path d = scratch(std::string("mpi_signal_") + sig);
    const fs::path out = d / "run";
    write(d / "go.sh",
          "export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1\n"
          "timeout -k 5 60 " +
              std::string(FF_MPIEXEC) + " --oversubscribe -np 2 " + FF_BINARY + " run " + torus +
              " --set grid=64 --steps 100000 --threads 1 --quiet --out " + out.string() +
              " >/dev/null 2>" + (d / "stderr").string() + " &\npid=$!\nsleep 3\npkill -" + sig +
              " -P $pid\nwait $pid\necho $? > " + (d / "rc").string() + "\n");
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_EQ(std::system(("bash " + (d / "go.sh").string()).c_str()), 0);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::stringstream rc, err;
    rc << std::ifstream(d / "rc").rdbuf(), err << std::ifstream(d / "stderr").rdbuf();
    SCOPED_TRACE(sig);
    EXPECT_LT(s, 60.0);
    EXPECT_EQ(std::stoi(rc.str()), std::string(sig) == "USR1" ? 138 : 1) << err.str();
    EXPECT_LE(lines(without_libevent(err.str())), 1) << err.str();
    std::vector<fs::path> ck;
    for (const auto& e : fs::directory_iterator(out))
      if (e.path().extension() == ".ck") ck.push_back(e.path());
    if (std::string(sig) == "USR1") {
      ASSERT_EQ(ck.size(), 1u);
      EXPECT_NE(err.str().find("interrupted by SIGUSR1 after step"), std::string::npos)
          << err.str();
      EXPECT_EQ(summary(out)["status"], "interrupted");
    }
    for (const fs::path& c : ck) EXPECT_NO_THROW(ff::verify_checkpoint(c)) << c;
  }
}

}  // namespace
#endif
