// The fuzz targets' regression suite: every file of tests/corpus (the broken inputs and what the
// fuzzers found) replayed through the targets of tests/fuzz in this build: each is read to its
// verdict, and nothing but input_error escapes (a crash, or a sanitizer's report under
// tools/test --sanitize, fails the suite).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "solver/commands/run.hpp"
#include "solver/scene/scene.hpp"
#include "tests/fuzz/fuzz.hpp"

namespace {
namespace fs = std::filesystem;

int replay(const char* kind, int (*target)(const std::uint8_t*, std::size_t)) {
  const fs::path dir = fs::path(FF_SOURCE_DIR) / "tests" / "corpus" / kind;
  int n = 0;
  if (!fs::exists(dir)) return 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::stringstream ss;
    ss << std::ifstream(e.path(), std::ios::binary).rdbuf();
    const std::string b = ss.str();
    EXPECT_NO_THROW(target(reinterpret_cast<const std::uint8_t*>(b.data()), b.size())) << e.path();
    ++n;
  }
  return n;
}

TEST(FuzzCorpus, TheSceneTargetReadsEveryCorpusFile) {
  EXPECT_GE(replay("scene", ff::fuzz_scene), 40);
}

TEST(FuzzCorpus, TheCsvTargetReadsEveryCorpusFile) { EXPECT_GE(replay("csv", ff::fuzz_csv), 20); }

TEST(FuzzCorpus, TheCheckpointTargetReadsEveryCorpusFile) {
  EXPECT_GE(replay("checkpoint", ff::fuzz_checkpoint), 10);
  replay("scene", ff::fuzz_checkpoint);  // text is not a checkpoint: refused at the magic
}

// The scene target refuses what the CLI refuses: a corpus scene read through it throws
// input_error (the target swallows it), so each is read to a verdict, not accepted.
TEST(FuzzCorpus, EveryCorpusSceneIsRefusedByTheReader) {
  const fs::path dir = fs::path(FF_SOURCE_DIR) / "tests" / "corpus" / "scene";
  for (const auto& e : fs::directory_iterator(dir)) {
    std::stringstream ss;
    ss << std::ifstream(e.path(), std::ios::binary).rdbuf();
    EXPECT_THROW(
        {
          const ff::scene sc = ff::scene_from_text(ss.str(), ff::fuzz_dir() + "/scene.toml", {});
          // what reads is refused when its fibers are read or its memory counted, as by run
          if (sc.kind == "fibers") ff::check_memory(sc, 8, ff::scene_fibers(sc, false));
          if (sc.grid > 512) throw ff::input_error("grid: the memory check");
        },
        ff::input_error)
        << e.path();
  }
}

}  // namespace
