// The broken-input corpus: the scenes, fiber files and command lines of tests/corpus/cases.tsv,
// and checkpoints mutated here from a real one. Each ends with its status, one line on stderr
// naming the problem (the same line in DIR/error.txt) and nothing else in DIR; none crashes or
// hangs (a 60 s timeout).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>

#include "tests/cli_util.hpp"

namespace {

const fs::path corpus_dir = fs::path(FF_SOURCE_DIR) / "tests" / "corpus";
const std::string ring_fibers =
    "steps = 2\n[[fibers]]\nfile = \"fibers.csv\"\nlaw = \"linear\"\nstiffness = 1.0\n"
    "spacing = 0.03\n";
const std::string ring_csv =
    "fiber,x,y,z\n0,0.7,0.5,0.5\n0,0.5,0.7,0.5\n0,0.3,0.5,0.5\n0,0.5,0.3,0.5\n";

struct broken {
  std::string kind, input;
  int status;
  std::string says;  // a piece of the expected line
};

std::vector<broken> cases() {
  std::vector<broken> all;
  std::ifstream in(corpus_dir / "cases.tsv");
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, '\t');) f.push_back(x);
    if (f.size() == 3) f.push_back("");
    EXPECT_EQ(f.size(), 4u) << line;
    if (f.size() == 4) all.push_back({f[0], f[1], std::stoi(f[2]), f[3]});
  }
  return all;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
  return s;
}

// The checks every broken input must pass: status, one line naming it, nothing but error.txt.
void expect_refused(const std::string& name, const result& r, int status, const std::string& says,
                    const fs::path& out) {
  EXPECT_EQ(r.status, status) << name << ": " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << name << ": " << r.err;
  EXPECT_EQ(r.err.rfind("fiberflow: error: ", 0), 0u) << name << ": " << r.err;
  EXPECT_NE(r.err.find(says), std::string::npos) << name << ": '" << says << "' not in " << r.err;
  std::vector<std::string> files;
  if (fs::exists(out))
    for (const auto& e : fs::directory_iterator(out)) files.push_back(e.path().filename());
  if (!files.empty()) {
    EXPECT_EQ(files, std::vector<std::string>{"error.txt"}) << name;
  }
}

result run_case(const broken& b, const fs::path& d) {
  const fs::path out = d / "out";
  const std::string quiet = " --quiet --out " + out.string() + " ";
  if (b.kind == "scene") {
    const fs::path scene = d / fs::path(b.input).filename();
    fs::copy_file(corpus_dir / b.input, scene);
    write(d / "fibers.csv", ring_csv);
    return run(quiet + scene.string(), d, "run", 60);
  }
  if (b.kind == "csv") {
    write(d / "scene.toml", ring_fibers);
    fs::copy_file(corpus_dir / b.input, d / "fibers.csv");
    return run(quiet + (d / "scene.toml").string(), d, "run", 60);
  }
  write(d / "torus.toml", "grid = 8\nsteps = 2\n");
  std::string args = replace_all(b.input, "{scene}", (d / "torus.toml").string());
  args = replace_all(args, "{dir}", d.string());
  const std::string sub = args.substr(0, args.find(' '));
  args = args.size() > sub.size() ? args.substr(sub.size()) : "";
  if (sub == "run" && args.find("--out") == std::string::npos) args += quiet;
  return run(args, d, sub, 60);
}

TEST(Inputs, EveryBrokenInputOfTheCorpusEndsWithItsStatusAndOneLine) {
  const auto all = cases();
  std::map<std::string, int> kinds;
  int i = 0;
  for (const broken& b : all) {
    const fs::path d = scratch("corpus_" + std::to_string(i++));
    expect_refused(b.kind + " " + b.input, run_case(b, d), b.status, b.says, d / "out");
    ++kinds[b.kind];
  }
  EXPECT_GE(kinds["scene"], 40);
  EXPECT_GE(kinds["csv"], 20);
  EXPECT_GE(kinds["cli"], 25);
}

// FNV-1a 64, written here from its definition (not the solver's): the checksum a checkpoint ends
// with, so that mutations of the header reach the checks behind the checksum.
std::uint64_t fnv1a(const std::string& b) {
  std::uint64_t h = 14695981039346656037ull;
  for (const unsigned char c : b) h = (h ^ c) * 1099511628211ull;
  return h;
}

struct checkpoint_parts {
  std::string head;  // magic and version
  nlohmann::json header;
  std::string payload;
};

checkpoint_parts split_checkpoint(const std::string& b) {
  std::uint64_t len;
  std::memcpy(&len, b.data() + 12, 8);
  return {b.substr(0, 12), nlohmann::json::parse(b.substr(20, len)),
          b.substr(20 + len, b.size() - 28 - len)};
}

std::string sealed(const std::string& head, const std::string& header, const std::string& payload) {
  const std::uint64_t len = header.size();
  std::string b = head + std::string(reinterpret_cast<const char*>(&len), 8) + header + payload;
  const std::uint64_t sum = fnv1a(b);
  return b.append(reinterpret_cast<const char*>(&sum), 8);
}

struct mutation {
  const char* name;
  std::string bytes;
  const char* says;
};

std::vector<mutation> mutations(const std::string& good) {
  const checkpoint_parts p = split_checkpoint(good);
  const auto edit = [&](const char* key, const nlohmann::json& v) {
    nlohmann::json h = p.header;
    if (v.is_discarded())
      h.erase(key);
    else
      h[key] = v;
    return sealed(p.head, h.dump(), p.payload);
  };
  const nlohmann::json gone = nlohmann::json::value_t::discarded;
  std::string flip_payload = good, flip_header = good, flip_sum = good, version = good, len = good;
  flip_payload[good.size() - 100] ^= 1, flip_header[30] ^= 4, flip_sum[good.size() - 1] ^= 0x80;
  version[8] = 9;
  const std::uint64_t huge = 1ull << 62;
  std::memcpy(&len[12], &huge, 8);
  const std::string h = p.header.dump();
  return {
      {"empty", "", "truncated: 0 bytes"},
      {"ten bytes", good.substr(0, 10), "truncated: 10 bytes"},
      {"wrong magic", "X" + good.substr(1), "is not a fiberflow checkpoint"},
      {"a scene file", "grid = 8\nsteps = 2\n# a scene, not a checkpoint\n", "not a fiberflow"},
      {"format version 9", version, "format version 9"},
      {"header length beyond the file", len, "is truncated"},
      {"cut in the header", good.substr(0, 40), "is truncated"},
      {"cut in half", good.substr(0, good.size() / 2), "corrupted or truncated"},
      {"last byte missing", good.substr(0, good.size() - 1), "corrupted or truncated"},
      {"zeros appended", good + std::string(1000, '\0'), "corrupted or truncated"},
      {"a payload bit flipped", flip_payload, "checksum mismatch"},
      {"a header bit flipped", flip_header, "checksum mismatch"},
      {"the checksum flipped", flip_sum, "checksum mismatch"},
      {"header not JSON", sealed(p.head, "{{{", p.payload), "unreadable header"},
      {"header a JSON list", sealed(p.head, "[1, 2]", p.payload), "unreadable header"},
      {"header cut", sealed(p.head, h.substr(0, h.size() / 2), p.payload), "unreadable header"},
      {"no precision", edit("precision", gone), "has no 'precision'"},
      {"no step", edit("step", gone), "has no 'step'"},
      {"no scene path", edit("scene_path", gone), "has no 'scene_path'"},
      {"precision a number", edit("precision", 3), "'precision' is not a string"},
      {"precision half", edit("precision", "half"), "half"},
      {"negative step", edit("step", -1), "'step' is not a step number"},
      {"step beyond 2^30", edit("step", 1ull << 40), "'step' is not a step number"},
      {"lattice of another size", edit("lattice_size", 5), "does not fit"},
      {"more points", edit("points", p.header["points"].get<long>() + 1), "does not fit"},
      {"sets a string", edit("sets", "grid=8"), "'sets' is not a list of strings"},
      {"sets with a bad grid", edit("sets", {"grid=7"}), "grid must be even"},
      {"sets with an unknown key", edit("sets", {"bogus=1"}), "unknown key 'bogus'"},
      {"unknown kernels", edit("kernels", "fast"), "--kernels must be simd or ref"},
      {"no scene text", edit("scene_text", gone), "has no 'scene_text'"},
      {"scene text a number", edit("scene_text", 3), "'scene_text' is not a string"},
      {"scene text not TOML", edit("scene_text", "grid = = 3"), "Error while parsing"},
      {"fiber texts a string", edit("fiber_texts", "x"), "'fiber_texts' is not a list of strings"},
      {"volumes a number", edit("volumes_initial", 3), "'volumes_initial' is not an object"},
      {"payload short", sealed(p.head, h, p.payload.substr(8)), "checkpoint"},
      {"payload long", sealed(p.head, h, p.payload + std::string(8, '\0')), "trailing bytes"},
  };
}

TEST(Inputs, EveryMutatedCheckpointIsRefusedWithOneLine) {
  const fs::path d = scratch("corpus_checkpoints");
  write(d / "torus.toml", "grid = 8\nsteps = 2\n");
  const std::string args = "--quiet --checkpoint-every 1 --steps 1 --out " + (d / "run").string();
  ASSERT_EQ(run(args + " " + (d / "torus.toml").string(), d).status, 0);
  std::stringstream ss;
  ss << std::ifstream(d / "run" / "checkpoint_1.ck", std::ios::binary).rdbuf();
  const std::string good = ss.str();
  ASSERT_GT(good.size(), 100u);
  ASSERT_EQ(run("--quiet --restart " + (d / "run" / "checkpoint_1.ck").string() + " --out " +
                    (d / "ok").string(),
                d)
                .status,
            0);  // the original restarts: each mutation is what breaks it
  const auto all = mutations(good);
  EXPECT_GE(all.size(), 25u);
  int i = 0;
  for (const mutation& m : all) {
    const fs::path file = d / ("m" + std::to_string(i++) + ".ck"), out = d / "out";
    write(file, m.bytes);
    fs::remove_all(out);
    expect_refused(m.name, run("--quiet --restart " + file.string() + " --out " + out.string(), d),
                   2, m.says, out);
  }
}

}  // namespace
