// The scene reader with --set overrides. Input: a scene's text, then (optional) a line "%%" and
// one override key=value per line. A scene that reads is taken on as a run would: its fibers
// read (files, inline points) or its torus built (lattices up to 32^3), and the memory check.
#include <filesystem>
#include <fstream>
#include <vector>

#include "solver/commands/run.hpp"
#include "tests/fuzz/fuzz.hpp"

namespace ff {

int fuzz_scene(const std::uint8_t* data, std::size_t size) {
  const std::string in(reinterpret_cast<const char*>(data), size);
  const std::size_t cut = in.find("\n%%\n");
  std::vector<std::string> sets;
  if (cut != std::string::npos)
    for (std::size_t p = cut + 4; p <= in.size();) {
      const std::size_t q = std::min(in.find('\n', p), in.size());
      sets.push_back(in.substr(p, q - p));
      p = q + 1;
    }
  try {
    const scene sc = scene_from_text(in.substr(0, cut), fuzz_dir() + "/scene.toml", sets);
    if (sc.kind == "fibers")  // its fiber files or inline points, read and checked
      check_memory(sc, 8, scene_fibers(sc, false));
    else if (sc.grid <= 32)
      check_memory(sc, 8, build_torus(sc.torus, sc.grid));
  } catch (const input_error&) {
  }
  return 0;
}

const std::string& fuzz_dir() {
  static const std::string dir = [] {
    namespace fs = std::filesystem;
    const fs::path d = fs::temp_directory_path() / "fiberflow-fuzz";
    fs::create_directories(d);
    std::ofstream(d / "fibers.csv") << "fiber,x,y,z\n0,0.7,0.5,0.5\n0,0.5,0.7,0.5\n0,0.3,0.5,0.5\n";
    return d.string();
  }();
  return dir;
}

}  // namespace ff
