// The VTK XML envelope: appended raw data with UInt64 headers, and the .pvd collection.
#include "solver/output/vtk.hpp"

#include <cstdint>
#include <cstdio>
#include <sstream>

#include "solver/output/atomic_file.hpp"

namespace ff {

std::size_t vtk_appended::add(const void* p, std::size_t bytes) {
  const std::size_t off = end;
  arrays.push_back({p, bytes});
  end += sizeof(std::uint64_t) + bytes;
  return off;
}

void write_vtk_file(const std::filesystem::path& file, const std::string& type,
                    const std::string& body, const vtk_appended& a) {
  atomic_file o(file);
  o.put("<?xml version=\"1.0\"?>\n<VTKFile type=\"" + type +
        "\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n" + body +
        "<AppendedData encoding=\"raw\">\n_");
  for (const auto& [p, bytes] : a.arrays) {
    const std::uint64_t n = bytes;
    o.put(&n, sizeof n), o.put(p, bytes);
  }
  o.put(std::string("\n</AppendedData>\n</VTKFile>\n"));
  o.commit();
}

std::string whole_extent(int n) {
  const std::string e = "0 " + std::to_string(n - 1);
  return e + " " + e + " " + e;
}
std::string spacing(int n) {
  char h[40];
  std::snprintf(h, sizeof h, "%.17g", 1.0 / n);
  return std::string(h) + " " + h + " " + h;
}

void finish_pvd(const std::filesystem::path& dir, const nlohmann::json& index) {
  std::ostringstream o;
  o.precision(17);
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" "
       "byte_order=\"LittleEndian\">\n<Collection>\n";
  for (const auto& f : index)
    for (const char* k : {"vti", "vtp"})
      o << "<DataSet timestep=\"" << f["t"].get<double>() << "\" part=\"" << (k[2] == 'i' ? 0 : 1)
        << "\" file=\"" << f[k].get<std::string>() << "\"/>\n";
  o << "</Collection>\n</VTKFile>\n";
  write_atomically(dir / "frames.pvd", o.str());
}

}  // namespace ff
