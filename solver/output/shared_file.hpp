// One output file written by every MPI rank at its own offsets (pwrite), as atomically as
// atomic_file: the temporary .NAME.tmp beside it, created by rank 0; each rank writes its parts
// and fsyncs; after a barrier rank 0 renames it into place and syncs the directory. A rank whose
// write fails throws output_error, which ends every rank (errors.hpp: status 4); NAME is left as
// it was.
#pragma once
#include <cstdint>
#include <filesystem>

#include "solver/ranks/slabs.hpp"

namespace ff {

class shared_file {
 public:
  shared_file(slabs& w, std::filesystem::path file);  // collective
  ~shared_file();                                     // not committed: the temporary goes
  shared_file(const shared_file&) = delete;
  shared_file& operator=(const shared_file&) = delete;
  void write(const void* p, std::size_t bytes, std::uint64_t at);
  void commit();  // collective

 private:
  [[noreturn]] void fail(int err);
  slabs& w_;
  std::filesystem::path file_, tmp_;
  int fd_ = -1;
};

}  // namespace ff
