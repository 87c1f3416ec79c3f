// Checkpoint files: atomic writes, the envelope (magic, version, checksum) and its checks.
#include "solver/output/checkpoint.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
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

// The header's keys are of the types they are read as (a header that parses but does not fit
// is refused here, not met later as a type error); those a restart needs are there.
void check_header(const nlohmann::json& h, const std::string& name, std::uint32_t version) {
  const bool v1 = version == 1;  // format 1 names its scene file; format 2 holds its text
  using J = nlohmann::json;
  const auto count = [](const J& v) {
    return v.is_number_unsigned() || (v.is_number_integer() && v.get<std::int64_t>() >= 0);
  };
  const auto text = [](const J& v) { return v.is_string(); };
  const auto real = [](const J& v) { return v.is_number() || v.is_null(); };  // NaN is null
  const auto texts = [](const J& v) {
    return v.is_array() &&
           std::all_of(v.begin(), v.end(), [](const J& e) { return e.is_string(); });
  };
  const auto volumes = [&](const J& v) {
    return v.is_object() && std::all_of(v.begin(), v.end(), real);
  };
  const auto step = [&](const J& v) { return count(v) && v.get<std::uint64_t>() <= 1u << 30; };
  const auto numbers = [](const J& v) {
    return v.is_array() &&
           std::all_of(v.begin(), v.end(), [](const J& e) { return e.is_number(); });
  };
  const auto loads = [&](const J& v) {  // the [[sources]]' Q, windkessels' P, supports' centres
    if (!v.is_object() || !v.contains("q") || !v.contains("windkessel") || !numbers(v["q"]) ||
        !numbers(v["windkessel"]) || v["q"].size() != v["windkessel"].size())
      return false;
    const bool at = v.contains("at");  // (not in checkpoints before it)
    return v.size() == 2u + at &&
           (!at || (numbers(v["at"]) && v["at"].size() == 3 * v["q"].size()));
  };
  const struct {
    const char* key;
    bool required;
    std::function<bool(const J&)> ok;
    const char* what;
  } keys[] = {{"scene_path", true, text, "a string"},
              {"scene_fingerprint", v1, text, "a string"},
              {"scene_text", !v1, text, "a string"},
              {"scene_name", false, text, "a string"},
              {"fiber_texts", !v1, texts, "a list of strings"},
              {"precision", true, text, "a string"},
              {"step", true, step, "a step number (0 to 2^30)"},
              {"lattice_size", true, count, "a count"},
              {"points", true, count, "a count"},
              {"f_size", true, count, "a count"},
              {"sets", false, texts, "a list of strings"},
              {"kernels", false, text, "a string"},
              {"volumes_initial", false, volumes, "an object of numbers"},
              {"sources_state", false, loads,
               "an object {q, windkessel[, at]} of as many numbers (at: 3 each)"}};
  for (const auto& k : keys) {
    const auto it = h.find(k.key);
    if (it == h.end()) {
      if (k.required) throw input_error(name + ": the header has no '" + k.key + "'");
    } else if (!k.ok(*it)) {
      throw input_error(name + ": the header's '" + k.key + "' is not " + k.what);
    }
  }
}

}  // namespace

checkpoint_writer::checkpoint_writer(const fs::path& file, const nlohmann::json& header)
    : f_(file, true), sum_(14695981039346656037ull) {
  const std::string h = header.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  const std::uint32_t v = checkpoint_version;
  const std::uint64_t len = h.size();
  put(magic, 8), put(&v, 4), put(&len, 8), put(h.data(), h.size());
}

void checkpoint_writer::put(const void* p, std::size_t bytes) {
  checksum c{sum_};
  c.add(p, bytes);
  sum_ = c.h;
  f_.put(p, bytes);
}

void checkpoint_writer::close() {
  const std::uint64_t sum = sum_;
  f_.put(&sum, 8);
  f_.commit();
}

std::string checkpoint_lead(const nlohmann::json& header) {
  const std::string h = header.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  const std::uint32_t v = checkpoint_version;
  const std::uint64_t len = h.size();
  std::string out(magic, 8);
  out.append(reinterpret_cast<const char*>(&v), 4).append(reinterpret_cast<const char*>(&len), 8);
  return out + h;
}

std::string checkpoint_bytes(const nlohmann::json& header, const std::string& payload) {
  const std::string h = header.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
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

checkpoint_source::checkpoint_source(const fs::path& file)
    : name_("checkpoint '" + file.string() + "'") {
  const std::string bad = unreadable_file(file.string(), "checkpoint");
  if (!bad.empty()) throw input_error("checkpoint " + bad);
  fd_ = ::open(file.c_str(), O_RDONLY);
  struct stat st {};
  if (fd_ < 0 || ::fstat(fd_, &st) != 0) throw input_error(name_ + " cannot be read");
  size_ = std::uint64_t(st.st_size);
}

checkpoint_source::checkpoint_source(std::string bytes, std::string name)
    : bytes_(std::move(bytes)), name_(std::move(name)), size_(bytes_.size()) {}

checkpoint_source::~checkpoint_source() {
  if (fd_ >= 0) ::close(fd_);
}

bool checkpoint_source::read(void* p, std::size_t bytes, std::uint64_t at) const {
  if (at > size_ || bytes > size_ - at) return false;
  if (fd_ < 0) return std::memcpy(p, bytes_.data() + at, bytes), true;
  char* c = static_cast<char*>(p);
  while (bytes > 0) {
    const ssize_t k = ::pread(fd_, c, bytes, off_t(at));
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    c += k, bytes -= std::size_t(k), at += std::uint64_t(k);
  }
  return true;
}

bool checkpoint_source::checksum_ok() const {
  if (size_ < 28) return false;
  checksum c;
  std::vector<char> chunk(1 << 20);
  for (std::uint64_t at = 0; at < size_ - 8; at += chunk.size()) {
    const std::size_t n = std::size_t(std::min<std::uint64_t>(chunk.size(), size_ - 8 - at));
    if (!read(chunk.data(), n, at)) return false;
    c.add(chunk.data(), n);
  }
  std::uint64_t sum = 0;
  return read(&sum, 8, size_ - 8) && sum == c.h;
}

void checkpoint_refused(const checkpoint_source& src, const std::string& why) {
  if (!src.checksum_ok())
    throw input_error(src.name() + " is corrupted or truncated (checksum mismatch)");
  throw input_error(why);
}

nlohmann::json read_checkpoint_header(const checkpoint_source& src, std::uint64_t& payload_at) {
  const std::string& name = src.name();
  char lead[20];
  if (!src.read(lead, 20, 0) || std::memcmp(lead, magic, 8) != 0)
    throw input_error(
        name + " is not a fiberflow checkpoint" +
        (src.size() < 20 ? " (truncated: " + std::to_string(src.size()) + " bytes)" : ""));
  std::uint32_t v;
  std::uint64_t len;
  std::memcpy(&v, lead + 8, 4), std::memcpy(&len, lead + 12, 8);
  if (v != checkpoint_version && v != 1)
    throw input_error(name + " has format version " + std::to_string(v) +
                      "; this fiberflow reads 1 and " + std::to_string(checkpoint_version));
  if (len > src.size() || 20 + len + 8 > src.size())
    throw input_error(name + " is truncated (" + std::to_string(src.size()) + " bytes)");
  std::string text(len, '\0');
  if (!src.read(text.data(), len, 20)) checkpoint_refused(src, name + " cannot be read");
  const nlohmann::json h = nlohmann::json::parse(text, nullptr, false);
  try {
    if (!h.is_object()) throw input_error(name + " has an unreadable header");
    check_header(h, name, v);
  } catch (const input_error& e) {
    checkpoint_refused(src, e.what());
  }
  payload_at = 20 + len;
  return h;
}

nlohmann::json verify_checkpoint(const fs::path& file) {
  const checkpoint_source src(file);
  std::uint64_t at = 0;
  const nlohmann::json h = read_checkpoint_header(src, at);
  if (!src.checksum_ok())
    throw input_error(src.name() + " is corrupted or truncated (checksum mismatch)");
  return h;
}

int checkpoint_step(const nlohmann::json& h) { return int(h.at("step").get<std::uint64_t>()); }

double initial_volume(const nlohmann::json& h, const char* layer) {
  const auto v = h.find("volumes_initial");
  if (v == h.end() || !v->contains(layer) || !(*v)[layer].is_number()) return NAN;
  return (*v)[layer].get<double>();
}

std::string file_fingerprint(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  const std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  checksum c;
  c.add(b.data(), b.size());
  return c.hex();
}

nlohmann::json checkpoint_header(const scene& sc, const step_config& cfg,
                                 const checkpoint_origin& from, int step, double vout, double vin) {
  std::error_code ec;
  nlohmann::json h = {{"scene_path", fs::weakly_canonical(from.scene_path, ec).string()},
                      {"scene_fingerprint", from.fingerprint},
                      {"scene_name", sc.name},
                      {"sets", from.sets},
                      {"kernels", from.kernels},
                      {"grid", sc.grid},
                      {"step", step},
                      {"time", step * cfg.dt},
                      {"dt", cfg.dt},
                      {"beta", cfg.beta},
                      {"rho", cfg.rho},
                      {"mu", cfg.mu},
                      {"kernel", kernel_name(cfg.kernel)},
                      {"interaction", interaction_name(cfg.interaction)},
                      {"coupling", coupling_name(cfg.coupling)},
                      {"newton_tol", cfg.newton_tol},
                      {"newton_max_iter", cfg.newton_max_iter},
                      {"newton_fixed_point", cfg.newton_fixed_point}};
  if (cfg.coupling == coupling_kind::implicit)
    h["implicit"] = {{"tol", cfg.implicit.tol},         {"rtol", cfg.implicit.rtol},
                     {"guess", cfg.implicit.guess},     {"max_iter", cfg.implicit.max_iter},
                     {"restart", cfg.implicit.restart}, {"beta", cfg.implicit.beta}};
  if (sc.kind == "torus") h["volumes_initial"] = {{"outer", vout}, {"inner", vin}};
  // What a restart needs of the scene, held here: its file's text and its fiber files' (the
  // fibers' reference points, laws, tethers: everything the CSV and the scene file gave).
  h["scene_text"] = sc.text;
  h["fiber_texts"] = nlohmann::json::array();
  for (const fiber_file_spec& f : sc.fibers) h["fiber_texts"].push_back(f.text);
  return h;
}

}  // namespace ff
