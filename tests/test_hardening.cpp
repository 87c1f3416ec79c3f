// What happens to long runs: Ctrl-C and SIGTERM save and restart bit for bit, a second Ctrl-C
// ends at once, kill -9 at random moments leaves the newest checkpoint readable, a full disk
// ends with status 4 and one line and keeps the previous checkpoint, a spreadsheet's CSV reads.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "solver/output/checkpoint.hpp"
#include "tests/cli_util.hpp"

namespace {

// `fiberflow run ARGS` in the background (sh -c "exec ...": the pid is fiberflow's).
pid_t spawn(const std::string& args, const fs::path& dir) {
  const std::string cmd = "exec " + std::string(FF_BINARY) + " run " + args + " >" +
                          (dir / "stdout").string() + " 2>" + (dir / "stderr").string();
  const pid_t pid = fork();
  if (pid == 0) {
    signal(SIGINT, SIG_DFL), signal(SIGTERM, SIG_DFL);
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

int wait_status(pid_t pid) {
  int st = 0;
  waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

bool wait_for(const fs::path& file, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!fs::exists(file))
    if (std::chrono::steady_clock::now() > end)
      return false;
    else
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
  return true;
}

std::string text_of(const fs::path& p) {
  std::stringstream ss;
  ss << std::ifstream(p).rdbuf();
  return ss.str();
}

int lines(const std::string& s) { return int(std::count(s.begin(), s.end(), '\n')); }

std::vector<fs::path> checkpoints(const fs::path& out) {  // complete ones, oldest first
  std::vector<fs::path> c;
  if (fs::exists(out))
    for (const auto& e : fs::directory_iterator(out))
      if (e.path().extension() == ".ck" && e.path().filename().string()[0] != '.')
        c.push_back(e.path());
  const auto step = [](const fs::path& p) { return std::atol(p.stem().c_str() + 11); };
  std::sort(c.begin(), c.end(),
            [&](const fs::path& a, const fs::path& b) { return step(a) < step(b); });
  return c;
}

const char* torus32 = "grid = 32\nsteps = 200\n";

// SIGNAL after the 5th step's checkpoint: the run saves, says so and exits 128 + SIGNAL; the
// restart from its checkpoint ends with the uninterrupted run's checksum.
void interrupt_and_restart(int sig, const char* name) {
  const fs::path d = scratch(std::string("signal_") + name);
  write(d / "t.toml", torus32);
  ASSERT_EQ(run("--quiet --out " + (d / "full").string() + " " + (d / "t.toml").string(), d).status,
            0);
  const pid_t pid = spawn(
      "--quiet --checkpoint-every 5 --out " + (d / "int").string() + " " + (d / "t.toml").string(),
      d);
  ASSERT_TRUE(wait_for(d / "int" / "checkpoint_5.ck", 120));
  kill(pid, sig);
  EXPECT_EQ(wait_status(pid), 128 + sig);
  const std::string err = text_of(d / "stderr");
  EXPECT_EQ(lines(err), 1) << err;
  EXPECT_NE(err.find(std::string("interrupted by ") + name), std::string::npos) << err;
  const auto ck = checkpoints(d / "int");
  ASSERT_FALSE(ck.empty());
  EXPECT_NE(err.find(ck.back().string()), std::string::npos) << err;  // the line names it
  const auto s = summary(d / "int");
  EXPECT_EQ(s["status"], "interrupted");
  EXPECT_LT(s["steps_completed"].get<int>(), 200);
  ASSERT_EQ(
      run("--quiet --restart " + ck.back().string() + " --out " + (d / "again").string(), d).status,
      0);
  EXPECT_EQ(summary(d / "again")["state_checksum"], summary(d / "full")["state_checksum"]);
}

TEST(Hardening, SigintSavesAndTheRestartIsBitwiseTheUninterruptedRun) {
  interrupt_and_restart(SIGINT, "SIGINT");
}

TEST(Hardening, SigtermSavesAndTheRestartIsBitwiseTheUninterruptedRun) {
  interrupt_and_restart(SIGTERM, "SIGTERM");
}

// The second SIGINT lands 3 ms after the first, inside the step under way (a 96^3 step and its
// checkpoint take far longer): the run ends there, says nothing and writes no summary, and the
// checkpoints already written restart.
TEST(Hardening, ASecondSigintEndsAtOnceAndLeavesThePreviousCheckpointValid) {
  const fs::path d = scratch("signal_twice");
  // 128^3: a step (about 80 ms) outlasts the gap between the signals, and the gap (20 ms) lets a
  // loaded machine deliver the first before the second is sent (two pending SIGINTs are one)
  write(d / "t.toml", "grid = 128\nsteps = 200\n");
  const pid_t pid = spawn(
      "--quiet --checkpoint-every 2 --out " + (d / "run").string() + " " + (d / "t.toml").string(),
      d);
  ASSERT_TRUE(wait_for(d / "run" / "checkpoint_2.ck", 300));
  kill(pid, SIGINT);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  kill(pid, SIGINT);
  EXPECT_EQ(wait_status(pid), 130);
  EXPECT_EQ(text_of(d / "stderr"), "");  // not the first signal's line: it ended at once
  EXPECT_FALSE(fs::exists(d / "run" / "summary.json"));
  const auto ck = checkpoints(d / "run");
  ASSERT_FALSE(ck.empty());
  EXPECT_EQ(
      run("--quiet --steps 1 --restart " + ck.back().string() + " --out " + (d / "again").string(),
          d)
          .status,
      0);
}

// kill -9 at 50 (to 150) random moments of a run writing a checkpoint every step: every
// checkpoint_*.ck left reads whole (checksum and header), the newest restarts, and a temporary left
// behind is either refused or complete, never half-read.
TEST(Hardening, KillNineAtRandomMomentsAlwaysLeavesTheNewestCheckpointReadable) {
  const fs::path d = scratch("kill9");
  write(d / "t.toml", "grid = 32\nsteps = 2000\n");
  // the kills fall between half the time to the first checkpoint and 0.4 s after it (this
  // build's speed: a sanitizer's is slower)
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t first = spawn("--quiet --checkpoint-every 1 --out " + (d / "first").string() + " " +
                                (d / "t.toml").string(),
                            d);
  ASSERT_TRUE(wait_for(d / "first" / "checkpoint_1.ck", 120));
  kill(first, SIGKILL), wait_status(first);
  const int ms =
      int(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  std::mt19937 rng(12);
  std::uniform_int_distribution<int> delay_ms(ms / 2, ms + 400);
  int kills = 0, with_checkpoint = 0, restarted = 0, temporaries = 0, refused = 0;
  // 50 kills, more (up to 150) while fewer than 25 left a checkpoint: a loaded machine's runs
  // are slower than the first one that set the delays
  for (int i = 0; i < 50 || (with_checkpoint < 25 && i < 150); ++i) {
    const fs::path out = d / "run";
    fs::remove_all(out);
    const pid_t pid = spawn(
        "--quiet --checkpoint-every 1 --out " + out.string() + " " + (d / "t.toml").string(), d);
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(rng)));
    kill(pid, SIGKILL), wait_status(pid), ++kills;
    for (const fs::path& c : checkpoints(out)) EXPECT_NO_THROW(ff::verify_checkpoint(c)) << c;
    for (const auto& e : fs::directory_iterator(fs::exists(out) ? out : d))
      if (e.path().filename().string()[0] == '.') {
        ++temporaries;
        try {
          ff::verify_checkpoint(e.path());  // killed between the last byte and rename
        } catch (const ff::input_error&) {
          ++refused;
        }
      }
    const auto ck = checkpoints(out);
    if (ck.empty()) continue;
    ++with_checkpoint;
    const result r = run(
        "--quiet --steps 1 --restart " + ck.back().string() + " --out " + (d / "again").string(),
        d);
    EXPECT_EQ(r.status, 0) << ck.back() << ": " << r.err;
    restarted += r.status == 0;
  }
  std::printf("kill -9: %d kills, %d left checkpoints, %d restarted; %d temporaries, %d refused\n",
              kills, with_checkpoint, restarted, temporaries, refused);
  EXPECT_EQ(restarted, with_checkpoint);
  EXPECT_GE(with_checkpoint, 25);  // most kills come after the first checkpoint
}

// A run killed in a directory where an earlier run ended leaves no summary of that earlier run
// to be taken for its own.
TEST(Hardening, AKilledRunLeavesNoEarlierRunsSummary) {
  const fs::path d = scratch("stale"), out = d / "run";
  write(d / "t.toml", "grid = 32\nsteps = 2000\n"), write(d / "short.toml", torus32);
  ASSERT_EQ(
      run("--quiet --steps 2 --out " + out.string() + " " + (d / "short.toml").string(), d).status,
      0);
  ASSERT_TRUE(fs::exists(out / "summary.json"));
  const pid_t pid = spawn(
      "--quiet --checkpoint-every 1 --out " + out.string() + " " + (d / "t.toml").string(), d);
  ASSERT_TRUE(wait_for(out / "checkpoint_3.ck", 120));
  kill(pid, SIGKILL), wait_status(pid);
  EXPECT_FALSE(fs::exists(out / "summary.json"));
}

// A tmpfs of `mb` MiB at d/disk (root only; the test skips otherwise).
bool small_disk(const fs::path& dir, int mb) {
  fs::create_directories(dir);
  return mount("tmpfs", dir.c_str(), "tmpfs", 0, ("size=" + std::to_string(mb) + "m").c_str()) == 0;
}

TEST(Hardening, AFullDiskEndsWithStatusFourOneLineAndThePreviousCheckpointsValid) {
  const fs::path d = scratch("disk_checkpoint"), disk = d / "disk";
  write(d / "t.toml", torus32);
  if (!small_disk(disk, 4)) GTEST_SKIP() << "cannot mount a tmpfs (not root)";
  const result r = run("--quiet --checkpoint-every 1 --out " + (disk / "run").string() + " " +
                           (d / "t.toml").string(),
                       d);
  const auto ck = checkpoints(disk / "run");
  std::vector<result> again;
  for (const fs::path& c : ck)
    again.push_back(run("--quiet --steps 1 --restart " + c.string() + " --out " +
                            (d / ("again" + std::to_string(again.size()))).string(),
                        d));
  umount(disk.c_str());
  EXPECT_EQ(r.status, 4);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("no space left on device while writing '" + (disk / "run").string()),
            std::string::npos)
      << r.err;
  EXPECT_EQ(ck.size(), 2u);  // 1.5 MB each: two fit in 4 MiB, the third does not
  for (const result& a : again) EXPECT_EQ(a.status, 0) << a.err;
}

TEST(Hardening, FramesAndTheSummaryOnAFullDiskEndWithStatusFourAndOneLine) {
  const fs::path d = scratch("disk_frames"), disk = d / "disk";
  write(d / "t.toml", torus32), write(d / "t8.toml", "grid = 8\nsteps = 2\n");
  if (!small_disk(disk, 1)) GTEST_SKIP() << "cannot mount a tmpfs (not root)";
  const result frames =
      run("--quiet --frames 1 --out " + (disk / "f").string() + " " + (d / "t.toml").string(), d);
  fs::remove_all(disk / "f");
  fs::create_directories(disk / "s");
  write(disk / "fill", std::string((1 << 20) - 4096, 'x'));  // one page left: diagnostics.csv's
  const result sum =
      run("--quiet --out " + (disk / "s").string() + " " + (d / "t8.toml").string(), d);
  umount(disk.c_str());
  EXPECT_EQ(frames.status, 4);
  EXPECT_EQ(lines(frames.err), 1) << frames.err;
  EXPECT_NE(frames.err.find("no space left on device while writing"), std::string::npos);
  EXPECT_NE(frames.err.find("frames"), std::string::npos) << frames.err;
  EXPECT_EQ(sum.status, 4);
  EXPECT_EQ(lines(sum.err), 1) << sum.err;
  EXPECT_NE(sum.err.find("summary.json"), std::string::npos) << sum.err;
}

// RLIMIT_FSIZE (any user): a file over the limit fails its write; status 4, one line.
TEST(Hardening, AFileOverTheSizeLimitEndsWithStatusFourAndOneLine) {
  const fs::path d = scratch("fsize");
  write(d / "t.toml", torus32);
  for (const char* what : {"--frames 1", "--checkpoint-every 1"}) {
    const std::string cmd = "ulimit -f 200; exec " + std::string(FF_BINARY) + " run --quiet " +
                            what + " --out " + (d / "run").string() + " " +
                            (d / "t.toml").string() + " 2>" + (d / "err").string();
    const int rc = std::system(("/bin/sh -c '" + cmd + "'").c_str());
    EXPECT_EQ(WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, 4) << what;
    const std::string err = text_of(d / "err");
    EXPECT_EQ(lines(err), 1) << what << ": " << err;
    EXPECT_NE(err.find("while writing '" + (d / "run").string()), std::string::npos) << err;
    fs::remove_all(d / "run");
  }
}

// A fiber CSV with a UTF-8 byte-order mark (as spreadsheets save it) is the same fibers.
TEST(Hardening, ACsvWithAByteOrderMarkReadsAsWithout) {
  const fs::path d = scratch("bom");
  std::string csv = "fiber,x,y,z\n";
  for (int k = 0; k < 40; ++k) {
    const double a = 2 * M_PI * k / 40;
    csv += "0," + std::to_string(0.5 + 0.2 * std::cos(a)) + "," +
           std::to_string(0.5 + 0.2 * std::sin(a)) + ",0.5\r\n";
  }
  write(d / "plain.csv", csv), write(d / "bom.csv", "\xEF\xBB\xBF" + csv);
  for (const char* f : {"plain", "bom"})
    write(d / (std::string(f) + ".toml"),
          std::string("grid = 32\nsteps = 3\n[[fibers]]\nfile = \"") + f +
              ".csv\"\nlaw = \"linear\"\nstiffness = 1.0\nspacing = 0.015625\n");
  ASSERT_EQ(
      run("--quiet --out " + (d / "p").string() + " " + (d / "plain.toml").string(), d).status, 0);
  const result r = run("--quiet --out " + (d / "b").string() + " " + (d / "bom.toml").string(), d);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(summary(d / "b")["state_checksum"], summary(d / "p")["state_checksum"]);
}

TEST(Hardening, AnOutputDirectoryThatCannotBeCreatedIsStatusFourNamingIt) {
  const fs::path d = scratch("no_out");
  write(d / "t.toml", "grid = 8\nsteps = 2\n"), write(d / "file", "a file, not a directory\n");
  for (const fs::path& out : {fs::path("/proc/fiberflow-cannot-write"), d / "file" / "sub"}) {
    const result r = run("--quiet --out " + out.string() + " " + (d / "t.toml").string(), d);
    EXPECT_EQ(r.status, 4) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("cannot create the output directory '" + out.string() + "'"),
              std::string::npos)
        << r.err;
  }
}

}  // namespace
