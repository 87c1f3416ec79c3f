// Checkpoint files: atomic writes, the envelope (magic, version, checksum) and its checks.
#include "solver/output/checkpoint.hpp"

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
void check_header(const nlohmann::json& h, const std::string& name) {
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
  const struct {
    const char* key;
    bool required;
    std::function<bool(const J&)> ok;
    const char* what;
  } keys[] = {{"scene_path", true, text, "a string"},
              {"scene_fingerprint", true, text, "a string"},
              {"precision", true, text, "a string"},
              {"step", true, step, "a step number (0 to 2^30)"},
              {"lattice_size", true, count, "a count"},
              {"points", true, count, "a count"},
              {"f_size", true, count, "a count"},
              {"sets", false, texts, "a list of strings"},
              {"kernels", false, text, "a string"},
              {"volumes_initial", false, volumes, "an object of numbers"}};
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

nlohmann::json open_checkpoint(const fs::path& file, std::string& payload) {
  const std::string name = "checkpoint '" + file.string() + "'";
  const std::string bad = unreadable_file(file.string(), "checkpoint");
  if (!bad.empty()) throw input_error("checkpoint " + bad);
  std::ifstream in(file, std::ios::binary | std::ios::ate);
  if (!in) throw input_error(name + " cannot be read");
  std::string b(std::size_t(in.tellg()), '\0');  // read once, at its size: no regrowth
  in.seekg(0).read(b.data(), std::streamsize(b.size()));
  if (!in) throw input_error(name + " cannot be read");
  return parse_checkpoint(std::move(b), name, payload);  // the payload keeps b's memory
}

nlohmann::json parse_checkpoint(std::string b, const std::string& name, std::string& payload) {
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
  check_header(h, name);
  b.resize(b.size() - 8), b.erase(0, 20 + len);  // in place: one copy of a large lattice
  payload = std::move(b);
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
  return h;
}

// --restart FILE: the scene, its overrides, precision and kernels from the checkpoint, which
// must belong to the scene file as it is now.
resume_point open_restart(run_options& o) {
  if (!o.sets.empty())
    throw input_error("--restart takes the scene and its parameters from the checkpoint: no --set");
  if (o.precision_given || o.kernels_given)
    throw input_error("--restart continues in the checkpoint's precision and kernels: no " +
                      std::string(o.precision_given ? "--precision" : "--kernels"));
  if (o.tolerance != 0)
    throw input_error(
        "--tolerance picks a configuration to run from the start, --restart "
        "continues the checkpoint's: not both");
  resume_point rp;
  rp.header = open_checkpoint(o.restart, rp.payload);
  const auto& h = rp.header;
  const std::string path = h.value("scene_path", "");
  std::error_code ec;  // a path a header makes up (too long, ...) is bad input, not an I/O error
  if (!o.scene.empty() && fs::weakly_canonical(o.scene, ec).string() != path)
    throw input_error("the checkpoint is of scene '" + path + "', not '" + o.scene + "'");
  if (!fs::is_regular_file(path, ec))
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
