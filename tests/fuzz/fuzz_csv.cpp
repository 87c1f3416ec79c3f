// The fiber CSV reader: the bytes as a fiber file of a [[fibers]] table.
#include "solver/scene/setup.hpp"
#include "tests/fuzz/fuzz.hpp"

namespace ff {

int fuzz_csv(const std::uint8_t* data, std::size_t size) {
  fiber_file_spec spec;
  spec.file = "fibers.csv", spec.law = law_kind::linear, spec.stiffness = 1, spec.spacing = 0.03;
  try {
    read_fiber_text(std::string(reinterpret_cast<const char*>(data), size), spec);
  } catch (const input_error&) {
  }
  return 0;
}

}  // namespace ff
