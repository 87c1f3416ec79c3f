// The error protocol of solver/ranks/errors.hpp.
#include "solver/ranks/errors.hpp"

#include <filesystem>
#include <iostream>

namespace ff {

void agree(slabs* w, int status, const std::string& message) {
  if (!w || w->size() < 2) {
    if (status) throw agreed_error(status, message, true);
    return;
  }
  const int first = w->first_where(status != 0);
  if (first == w->size()) return;
  int st = status;
  std::string m = message;
  w->broadcast(st, first), w->broadcast(m, first);
  throw agreed_error(st, m, w->rank() == first);
}

int error_status(const std::exception& e, std::string& line) {
  const std::string why = one_line(e.what());
  if (const auto* a = dynamic_cast<const agreed_error*>(&e)) return line = why, a->status;
  if (dynamic_cast<const input_error*>(&e)) return line = "error: " + why, exit_bad_input;
  if (dynamic_cast<const output_error*>(&e) ||
      dynamic_cast<const std::filesystem::filesystem_error*>(&e))
    return line = "error: " + why, exit_output;
  if (dynamic_cast<const std::bad_alloc*>(&e))
    return line = "error: out of memory (" + why + ")", exit_out_of_memory;
  if (dynamic_cast<const std::logic_error*>(&e))
    return line = "error: internal error: " + why, exit_unstable;
  if (dynamic_cast<const std::runtime_error*>(&e))  // a blow-up (the relaxation's, a study's)
    return line = "unstable: " + why, exit_unstable;
  return line = "error: internal error: " + why, exit_unstable;
}

void say_error(const std::string& line) {
  const slabs* w = slabs::world();
  std::string out = line;
  if (w && w->size() > 1 && w->rank() != 0) {  // "error on rank 1: ..."
    const std::size_t colon = out.find(':');
    out.insert(colon == std::string::npos ? 0 : colon, " on rank " + std::to_string(w->rank()));
  }
  std::cerr << "fiberflow: " << out << std::endl;
}

}  // namespace ff
