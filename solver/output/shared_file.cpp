// The shared output file of the MPI ranks (shared_file.hpp): POSIX pwrite and fsync.
#include "solver/output/shared_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>

#include "solver/output/atomic_file.hpp"
#include "solver/scene/scene.hpp"
#include "solver/store/plane_store.hpp"

namespace ff {
namespace fs = std::filesystem;

shared_file::shared_file(slabs& w, fs::path file) : w_(w), file_(std::move(file)) {
  const fs::path dir = file_.parent_path().empty() ? fs::path(".") : file_.parent_path();
  tmp_ = dir / ("." + file_.filename().string() + ".tmp");
  if (w_.rank() == 0) fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int err = errno;
  if (w_.rank() == 0 && fd_ < 0) fail(err);
  w_.any(false);  // rank 0 made it empty before the others open it (O_CREAT: a file system
                  // that shows it late, as NFS may, makes it then)
  if (w_.rank() != 0 && (fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT, 0644)) < 0) fail(errno);
}

shared_file::~shared_file() {
  if (fd_ < 0) return;
  ::close(fd_);
  std::error_code ec;
  if (w_.rank() == 0) fs::remove(tmp_, ec);
}

void shared_file::fail(int err) {
  if (fd_ >= 0) ::close(fd_), fd_ = -1;
  if (w_.rank() == 0) {
    std::error_code ec;
    fs::remove(tmp_, ec);
  }
  throw output_error(write_failure(err, file_));  // this rank says it and ends every rank
}

void shared_file::write(const void* p, std::size_t bytes, std::uint64_t at) {
  const char* c = static_cast<const char*>(p);
  while (bytes > 0) {
    const ssize_t k = ::pwrite(fd_, c, bytes, off_t(at));
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) fail(k < 0 ? errno : ENOSPC);
    c += k, bytes -= std::size_t(k), at += std::uint64_t(k);
  }
}

void shared_file::commit() {
  if (::fsync(fd_) != 0) fail(errno);
  if (::close(fd_) != 0) fd_ = -1, fail(errno);
  fd_ = -1;
  w_.any(false);  // every rank's part is on disk
  if (w_.rank() != 0) return;
  if (std::rename(tmp_.c_str(), file_.c_str()) != 0) {
    const int err = errno;
    std::error_code ec;
    fs::remove(tmp_, ec);
    throw output_error(write_failure(err, file_));
  }
  const fs::path dir = file_.parent_path().empty() ? fs::path(".") : file_.parent_path();
  const int d = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (d >= 0) ::fsync(d), ::close(d);
}

}  // namespace ff
