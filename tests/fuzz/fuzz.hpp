// libFuzzer targets of the readers of what a user hands fiberflow. Each target is a function
// fuzz_<name>(data, size) that reads the bytes as fiberflow would and returns 0; input_error is
// the expected answer to a bad input, anything else escaping (or a sanitizer report) a finding.
// FF_FUZZ_ENTRY makes one of them the fuzzer's entry point (built by tools/fuzz); the test suite
// links all three and replays tests/corpus through them (tests/test_fuzz_corpus.cpp).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

namespace ff {
int fuzz_scene(const std::uint8_t* data, std::size_t size);
int fuzz_csv(const std::uint8_t* data, std::size_t size);
int fuzz_checkpoint(const std::uint8_t* data, std::size_t size);
// A scratch directory for the targets (fiber files a scene names), made once.
const std::string& fuzz_dir();
}  // namespace ff

#ifdef FF_FUZZ_ENTRY
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return ff::FF_FUZZ_ENTRY(data, size);
}
#endif
