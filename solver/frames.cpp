// The .npy writer of the frames (NumPy format 1.0).
#include "solver/frames.hpp"

#include <fstream>
#include <stdexcept>

namespace ff {

void write_npy(const std::filesystem::path& file, const std::vector<int>& shape,
               const double* data) {
  std::string dims;
  size_t count = 1;
  for (int d : shape) dims += std::to_string(d) + ", ", count *= size_t(d);
  std::string header = "{'descr': '<f8', 'fortran_order': False, 'shape': (" + dims + "), }";
  header.append(63 - (10 + header.size()) % 64, ' ').push_back('\n');  // 64-byte aligned data
  const unsigned short len = static_cast<unsigned short>(header.size());
  std::ofstream o(file, std::ios::binary);
  o.write("\x93NUMPY\x01\x00", 8);
  o.put(char(len & 0xff)).put(char(len >> 8));
  o << header;
  o.write(reinterpret_cast<const char*>(data), std::streamsize(count * sizeof(double)));
  if (!o) throw std::runtime_error("cannot write " + file.string());
}

}  // namespace ff
