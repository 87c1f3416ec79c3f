// Running the fiberflow binary from the tests: a scratch directory, the status and stderr.
#pragma once
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace {
namespace fs = std::filesystem;

struct result {
  int status;
  std::string err;
};

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / "ff_test_cli" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// s without the warnings of mpirun's bundled libevent ("[warn] Epoll MOD(1) on fd 25 failed ...:
// Bad file descriptor", met on this machine under load when mpirun tore down, after SIGINT or a
// rank's error): mpirun's lines, not ours.
inline std::string without_libevent(const std::string& s) {
  std::istringstream in(s);
  std::string out;
  for (std::string line; std::getline(in, line);)
    if (line.rfind("[warn] Epoll", 0) != 0) out += line + "\n";
  return out;
}

result run(const std::string& args, const fs::path& dir, const std::string& sub = "run",
           int timeout_s = 300) {
  const std::string cmd = "timeout " + std::to_string(timeout_s) + " " + std::string(FF_BINARY) +
                          " " + sub + " " + args + " >" + (dir / "stdout").string() + " 2>" +
                          (dir / "stderr").string();
  const int rc = std::system(cmd.c_str());
  std::stringstream ss;
  ss << std::ifstream(dir / "stderr").rdbuf();
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, ss.str()};
}

// A run's summary.json.
inline nlohmann::json summary(const fs::path& out) {
  return nlohmann::json::parse(std::ifstream(out / "summary.json"));
}

// A CSV line's cells, an empty last one kept ("1,2," has three; an empty cell is a NaN).
inline std::vector<std::string> csv_cells(const std::string& line) {
  std::vector<std::string> cells(1);
  for (char c : line)
    if (c == ',')
      cells.emplace_back();
    else
      cells.back().push_back(c);
  return cells;
}

inline void write(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

}  // namespace
