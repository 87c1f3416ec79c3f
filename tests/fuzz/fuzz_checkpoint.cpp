// The checkpoint reader: the bytes as a checkpoint, then the same bytes with the checksum they
// should have (the fuzzer would not find it), so that mutations reach the header's and the
// payload's checks; what reads is restored into a 8^3 torus solver of its precision, as
// run --restart does (the seeds are checkpoints of that scene: tools/fuzz).
#include <cstring>

#include "solver/commands/run.hpp"
#include "solver/output/checkpoint.hpp"
#include "solver/output/checkpoint_read.hpp"
#include "solver/output/summary.hpp"
#include "tests/fuzz/fuzz.hpp"

namespace ff {
namespace {

template <class T>
ib_solver<T>& solver() {
  static const scene sc = builtin_torus(8);
  static const std::vector<group_init> init = build_torus(sc.torus, sc.grid);
  static ib_solver<T> s(scene_config(sc, true), init);
  return s;
}

void restore(const std::string& bytes) {
  const checkpoint_source src(bytes, "checkpoint 'fuzz.ck'");
  std::uint64_t at = 0;
  const nlohmann::json h = read_checkpoint_header(src, at);
  if (h.at("precision") == "float")
    read_state<float>(src, h, at, solver<float>());
  else
    read_state<double>(src, h, at, solver<double>());
  checkpoint_step(h), initial_volume(h, "outer"), initial_volume(h, "inner");
}

}  // namespace

int fuzz_checkpoint(const std::uint8_t* data, std::size_t size) {
  std::string b(reinterpret_cast<const char*>(data), size);
  try {
    restore(b);
  } catch (const input_error&) {
  }
  if (b.size() < 28) return 0;
  checksum c;
  c.add(b.data(), b.size() - 8);
  std::memcpy(&b[b.size() - 8], &c.h, 8);
  try {
    restore(b);
  } catch (const input_error&) {
  }
  return 0;
}

}  // namespace ff
