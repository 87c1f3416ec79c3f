// Child processes for the tradeoff and stability studies.
#include "solver/commands/trial.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

extern char** environ;

namespace ff {

trial_result run_trial(const std::vector<std::string>& args, const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  std::vector<std::string> argv = {"fiberflow", "run"};
  argv.insert(argv.end(), args.begin(), args.end());
  for (const char* a : {"--out", dir.c_str(), "--quiet"}) argv.emplace_back(a);
  std::vector<char*> cargv;
  for (auto& a : argv) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  const std::string log = (dir / "run.log").string();
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid;
  const int rc = posix_spawn(&pid, "/proc/self/exe", &fa, nullptr, cargv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("cannot start a child fiberflow run");
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) throw std::runtime_error("lost a child fiberflow run");
  trial_result r;
  if (WIFEXITED(status)) r.exit_status = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  std::ifstream in(dir / "summary.json");
  if (in) r.summary = nlohmann::json::parse(in, nullptr, false);
  // The child's own peak (summary.json's VmHWM): wait4's ru_maxrss would include the parent's.
  if (r.summary.is_object()) r.peak_rss_mb = r.summary.value("peak_rss_mb", 0.0);
  return r;
}

std::string trial_status(const trial_result& r) {
  if (r.signal) return "crashed (signal " + std::to_string(r.signal) + ")";
  if (r.exit_status == 0) return "ok";
  if (r.exit_status == 3) return "unstable";
  if (r.exit_status == 2) return "bad input";
  return "failed (exit " + std::to_string(r.exit_status) + ")";
}

}  // namespace ff

namespace ff {

std::string exact(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

std::string readable(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

bool draw_with(const std::string& script, const std::filesystem::path& dir) {
  const std::string cmd = "/usr/bin/python3 '" FF_SOURCE_DIR "/tools/" + script + "' '" +
                          dir.string() + "' >'" + (dir / (script + ".log")).string() + "' 2>&1";
  const bool ok = std::system(cmd.c_str()) == 0;
  if (!ok)
    std::cerr << "fiberflow: warning: " << script << " failed (see " << (dir / (script + ".log"))
              << "); the data are written\n";
  return ok;
}

}  // namespace ff
