// Output files written whole or not at all: DIR/.NAME.tmp, then rename over NAME. A run killed
// or out of disk leaves the file as it was; a failed write says why in one line naming the file.
#pragma once
#include <cstdio>
#include <filesystem>
#include <string>

namespace ff {

class atomic_file {
 public:
  // sync: fsync the file before the rename and the directory after (checkpoints).
  explicit atomic_file(std::filesystem::path file, bool sync = false);
  ~atomic_file();  // not committed: the temporary file is removed, NAME is untouched
  atomic_file(const atomic_file&) = delete;
  atomic_file& operator=(const atomic_file&) = delete;
  void put(const void* p, std::size_t bytes);
  void put(const std::string& s) { put(s.data(), s.size()); }
  void commit();  // flush, close, (sync), rename; output_error on failure
  const std::filesystem::path& path() const { return file_; }

 private:
  std::filesystem::path file_, tmp_;
  std::FILE* f_ = nullptr;
  bool sync_;
  [[noreturn]] void fail(int err);
};

// `bytes` into `file` through an atomic_file.
void write_atomically(const std::filesystem::path& file, const std::string& bytes,
                      bool sync = false);

// "no space left on device while writing 'FILE'": strerror(err), lower case, and the file.
std::string write_failure(int err, const std::filesystem::path& file);

}  // namespace ff
