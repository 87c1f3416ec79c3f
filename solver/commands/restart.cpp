// run --restart: the checkpoint's header, and the scene, overrides, precision and kernels it
// names, checked against the scene file as it is now.
#include <filesystem>

#include "solver/commands/run.hpp"
#include "solver/output/checkpoint.hpp"

namespace ff {
namespace fs = std::filesystem;

void check_origin(const nlohmann::json& h, run_options& o);

// --restart FILE: the scene, its overrides, precision and kernels from the checkpoint, which
// must belong to the scene file as it is now.
resume_point open_restart(run_options& o) {
  if (!o.sets.empty())
    throw input_error("--restart takes the scene and its parameters from the checkpoint: no --set");
  if (o.precision_given || o.kernels_given)
    throw input_error("--restart continues in the checkpoint's precision and kernels: no " +
                      std::string(o.precision_given ? "--precision" : "--kernels"));
  if (o.tolerance != 0)
    throw input_error(
        "--tolerance picks a configuration to run from the start, --restart "
        "continues the checkpoint's: not both");
  resume_point rp;
  rp.src = std::make_shared<checkpoint_source>(fs::path(o.restart));
  rp.header = read_checkpoint_header(*rp.src, rp.payload_at);
  try {
    check_origin(rp.header, o);
  } catch (const input_error& e) {
    checkpoint_refused(*rp.src, e.what());  // (a bit flipped in the header says so)
  }
  return rp;
}

// The checkpoint's scene, which must be the scene file as it is now, and its overrides,
// precision and kernels into o.
void check_origin(const nlohmann::json& h, run_options& o) {
  const std::string path = h.value("scene_path", "");
  o.sets = h.value("sets", std::vector<std::string>{});
  o.precision = h.value("precision", "");
  o.kernels = h.value("kernels", "simd");
  std::error_code ec;  // a path a header makes up (too long, ...) is bad input, not an I/O error
  if (!o.scene.empty() && fs::weakly_canonical(o.scene, ec).string() != path)
    throw input_error("the checkpoint is of scene '" + path + "', not '" + o.scene + "'");
  if (h.contains("scene_text")) {  // format 2: the scene and its fibers, as they were read
    // (a scene given as text has no path: its name stands for the file's, which names the run)
    o.scene = !path.empty() ? path : h.value("scene_name", std::string("scene")) + ".toml";
    o.scene_text = h["scene_text"].get<std::string>();
    o.fiber_texts = h["fiber_texts"].get<std::vector<std::string>>();
    return;  // (the files themselves may have moved or changed since: they are not read)
  }
  if (!fs::is_regular_file(path, ec))
    throw input_error("the checkpoint's scene file '" + path + "' is gone");
  if (file_fingerprint(path) != h.value("scene_fingerprint", ""))
    throw input_error("the scene file '" + path + "' changed since the checkpoint was written");
  o.scene = path;
}

scene run_scene(const run_options& o) {
  if (o.scene_text.empty()) return load_scene(o.scene, o.sets);
  return scene_from_text(o.scene_text, o.scene, o.sets, &o.fiber_texts);
}

}  // namespace ff
