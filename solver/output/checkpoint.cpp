// Checkpoint files: atomic writes, the envelope (magic, version, checksum) and its checks.
#include "solver/output/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>

#include "solver/output/summary.hpp"

namespace ff {
namespace fs = std::filesystem;
namespace {

const char magic[8] = {'F', 'F', 'C', 'K', 'P', 'T', 0, 0};

std::uint64_t fnv(const std::string& bytes, size_t n) {
  checksum c;
  c.add(bytes.data(), n);
  return c.h;
}

void sync_path(const fs::path& p, int flags) {
  const int fd = ::open(p.c_str(), flags);
  if (fd >= 0) ::fsync(fd), ::close(fd);
}

}  // namespace

void write_atomically(const fs::path& file, const std::string& bytes) {
  const fs::path dir = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  const fs::path tmp = dir / ("." + file.filename().string() + ".tmp");
  {
    std::ofstream o(tmp, std::ios::binary | std::ios::trunc);
    o.write(bytes.data(), std::streamsize(bytes.size()));
    o.flush();
    if (!o) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw output_error("cannot write '" + file.string() + "'");
    }
  }
  sync_path(tmp, O_RDONLY);
  fs::rename(tmp, file);
  sync_path(dir, O_RDONLY | O_DIRECTORY);
}

checkpoint_writer::checkpoint_writer(const fs::path& file, const nlohmann::json& header)
    : file_(file), sum_(14695981039346656037ull) {
  const fs::path dir = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  tmp_ = dir / ("." + file.filename().string() + ".tmp");
  f_ = std::fopen(tmp_.c_str(), "wb");
  if (!f_) fail("cannot create");
  const std::string h = header.dump();
  const std::uint32_t v = checkpoint_version;
  const std::uint64_t len = h.size();
  put(magic, 8), put(&v, 4), put(&len, 8), put(h.data(), h.size());
}

checkpoint_writer::~checkpoint_writer() {
  if (!f_) return;
  std::fclose(f_);
  std::error_code ec;
  fs::remove(tmp_, ec);  // not closed: an error on the way, the old checkpoints stay
}

void checkpoint_writer::fail(const std::string& what) {
  throw output_error(what + " the checkpoint '" + file_.string() + "': " + std::strerror(errno));
}

void checkpoint_writer::put(const void* p, std::size_t bytes) {
  checksum c{sum_};
  c.add(p, bytes);
  sum_ = c.h;
  if (bytes && std::fwrite(p, 1, bytes, f_) != bytes) fail("cannot write");
}

void checkpoint_writer::close() {
  const std::uint64_t sum = sum_;
  if (std::fwrite(&sum, 8, 1, f_) != 1 || std::fflush(f_) != 0 || ::fsync(fileno(f_)) != 0)
    fail("cannot write");
  std::fclose(f_);
  f_ = nullptr;
  std::error_code ec;
  fs::rename(tmp_, file_, ec);
  if (ec)
    throw output_error("cannot write the checkpoint '" + file_.string() + "': " + ec.message());
  const fs::path dir = file_.parent_path().empty() ? fs::path(".") : file_.parent_path();
  sync_path(dir, O_RDONLY | O_DIRECTORY);
}

std::string checkpoint_bytes(const nlohmann::json& header, const std::string& payload) {
  const std::string h = header.dump();
  std::string out(magic, 8);
  const std::uint32_t v = checkpoint_version;
  const std::uint64_t len = h.size();
  out.append(reinterpret_cast<const char*>(&v), 4).append(reinterpret_cast<const char*>(&len), 8);
  out += h;
  out += payload;
  const std::uint64_t sum = fnv(out, out.size());
  out.append(reinterpret_cast<const char*>(&sum), 8);
  return out;
}

nlohmann::json open_checkpoint(const fs::path& file, std::string& payload) {
  const std::string name = "checkpoint '" + file.string() + "'";
  std::ifstream in(file, std::ios::binary);
  if (!in) throw input_error(name + " not found");
  const std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (b.size() < 20 || b.compare(0, 8, std::string(magic, 8)) != 0)
    throw input_error(
        name + " is not a fiberflow checkpoint" +
        (b.size() < 20 ? " (truncated: " + std::to_string(b.size()) + " bytes)" : ""));
  std::uint32_t v;
  std::uint64_t len;
  std::memcpy(&v, b.data() + 8, 4), std::memcpy(&len, b.data() + 12, 8);
  if (v != checkpoint_version)
    throw input_error(name + " has format version " + std::to_string(v) +
                      "; this fiberflow reads " + std::to_string(checkpoint_version));
  if (len > b.size() || 20 + len + 8 > b.size())
    throw input_error(name + " is truncated (" + std::to_string(b.size()) + " bytes)");
  std::uint64_t sum;
  std::memcpy(&sum, b.data() + b.size() - 8, 8);
  if (sum != fnv(b, b.size() - 8))
    throw input_error(name + " is corrupted or truncated (checksum mismatch)");
  const nlohmann::json h = nlohmann::json::parse(b.substr(20, len), nullptr, false);
  if (!h.is_object()) throw input_error(name + " has an unreadable header");
  payload = b.substr(20 + len, b.size() - 8 - 20 - len);
  return h;
}

std::string file_fingerprint(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  const std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  checksum c;
  c.add(b.data(), b.size());
  return c.hex();
}

// --restart FILE: the scene, its overrides, precision and kernels from the checkpoint, which
// must belong to the scene file as it is now.
resume_point open_restart(run_options& o) {
  resume_point rp;
  rp.header = open_checkpoint(o.restart, rp.payload);
  const auto& h = rp.header;
  if (!o.sets.empty())
    throw input_error("--restart takes the scene and its parameters from the checkpoint: no --set");
  const std::string path = h.value("scene_path", "");
  if (!o.scene.empty() && fs::weakly_canonical(o.scene).string() != path)
    throw input_error("the checkpoint is of scene '" + path + "', not '" + o.scene + "'");
  if (!fs::is_regular_file(path))
    throw input_error("the checkpoint's scene file '" + path + "' is gone");
  if (file_fingerprint(path) != h.value("scene_fingerprint", ""))
    throw input_error("the scene file '" + path + "' changed since the checkpoint was written");
  o.scene = path;
  o.sets = h.value("sets", std::vector<std::string>{});
  o.precision = h.value("precision", "");
  o.kernels = h.value("kernels", "simd");
  return rp;
}

}  // namespace ff
