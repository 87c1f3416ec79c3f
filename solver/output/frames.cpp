// The .npy writer of the frames (NumPy format 1.0).
#include "solver/output/frames.hpp"

#include <fstream>
#include <stdexcept>

#include "solver/output/atomic_file.hpp"

namespace ff {

std::string npy_header(const std::vector<int>& shape) {
  std::string dims;
  for (int d : shape) dims += std::to_string(d) + ", ";
  std::string header = "{'descr': '<f8', 'fortran_order': False, 'shape': (" + dims + "), }";
  header.append(63 - (10 + header.size()) % 64, ' ').push_back('\n');  // 64-byte aligned data
  const unsigned short len = static_cast<unsigned short>(header.size());
  const char lead[10] = {'\x93', 'N', 'U', 'M', 'P', 'Y', 1, 0, char(len & 0xff), char(len >> 8)};
  return std::string(lead, 10) + header;
}

void write_npy(const std::filesystem::path& file, const std::vector<int>& shape,
               const double* data) {
  size_t count = 1;
  for (int d : shape) count *= size_t(d);
  atomic_file o(file);
  o.put(npy_header(shape)), o.put(data, count * sizeof(double));
  o.commit();
}

std::vector<double> read_npy(const std::filesystem::path& file, std::vector<int>& shape) {
  std::ifstream in(file, std::ios::binary);
  char magic[10];
  if (!in.read(magic, 10) || std::string(magic, 8) != std::string("\x93NUMPY\x01\x00", 8))
    throw input_error(file.string() + ": not an .npy file (format 1.0)");
  const size_t len = (unsigned char)magic[8] | (size_t((unsigned char)magic[9]) << 8);
  std::string header(len, ' ');
  in.read(&header[0], std::streamsize(len));
  if (header.find("'descr': '<f8'") == std::string::npos ||
      header.find("'fortran_order': False") == std::string::npos)
    throw input_error(file.string() + ": not float64 in C order");
  const size_t open = header.find("'shape': ("), close = header.find(')', open);
  if (open == std::string::npos || close == std::string::npos)
    throw input_error(file.string() + ": no shape in the header");
  shape.clear();
  size_t count = 1;
  for (size_t p = open + 10; p < close;) {
    const size_t q = header.find_first_of(",)", p);
    const std::string item = header.substr(p, q - p);
    if (item.find_first_not_of(' ') != std::string::npos) {
      shape.push_back(std::stoi(item));
      count *= size_t(shape.back());
    }
    p = q + 1;
  }
  std::vector<double> data(count);
  if (!in.read(reinterpret_cast<char*>(data.data()), std::streamsize(count * sizeof(double))))
    throw input_error(file.string() + ": truncated");
  return data;
}

}  // namespace ff
