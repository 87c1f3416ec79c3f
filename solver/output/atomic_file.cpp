// Atomic output files: a temporary beside the target, checked writes, rename.
#include "solver/output/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstring>

#include "solver/store/plane_store.hpp"

namespace ff {
namespace fs = std::filesystem;

namespace {
void sync_path(const fs::path& p, int flags) {
  const int fd = ::open(p.c_str(), flags);
  if (fd >= 0) ::fsync(fd), ::close(fd);
}
fs::path dir_of(const fs::path& file) {
  return file.parent_path().empty() ? fs::path(".") : file.parent_path();
}
}  // namespace

std::string write_failure(int err, const fs::path& file) {
  std::string why = err ? std::strerror(err) : "write failed";
  if (!why.empty() && !(why.size() > 1 && std::isupper((unsigned char)why[1])))
    why[0] = char(std::tolower((unsigned char)why[0]));
  return why + " while writing '" + file.string() + "'";
}

atomic_file::atomic_file(fs::path file, bool sync) : file_(std::move(file)), sync_(sync) {
  tmp_ = dir_of(file_) / ("." + file_.filename().string() + ".tmp");
  f_ = std::fopen(tmp_.c_str(), "wb");
  if (!f_) fail(errno);
}

atomic_file::~atomic_file() {
  if (!f_) return;
  std::fclose(f_);
  std::error_code ec;
  fs::remove(tmp_, ec);
}

void atomic_file::fail(int err) {
  if (f_) {
    std::fclose(f_), f_ = nullptr;
    std::error_code ec;
    fs::remove(tmp_, ec);
  }
  throw output_error(write_failure(err, file_));
}

void atomic_file::put(const void* p, std::size_t bytes) {
  errno = 0;
  if (bytes && std::fwrite(p, 1, bytes, f_) != bytes) fail(errno);
}

void atomic_file::commit() {
  errno = 0;
  if (std::fflush(f_) != 0 || (sync_ && ::fsync(fileno(f_)) != 0)) fail(errno);
  std::FILE* f = f_;
  f_ = nullptr;
  if (std::fclose(f) != 0) {
    const int err = errno;
    std::error_code ec;
    fs::remove(tmp_, ec);
    throw output_error(write_failure(err, file_));
  }
  if (std::rename(tmp_.c_str(), file_.c_str()) != 0) {
    const int err = errno;
    std::error_code ec;
    fs::remove(tmp_, ec);
    throw output_error(write_failure(err, file_));
  }
  if (sync_) sync_path(dir_of(file_), O_RDONLY | O_DIRECTORY);
}

void write_atomically(const fs::path& file, const std::string& bytes, bool sync) {
  atomic_file f(file, sync);
  f.put(bytes);
  f.commit();
}

}  // namespace ff
