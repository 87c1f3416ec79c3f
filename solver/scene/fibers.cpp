// A scene's fibers as built: the torus's layers, or the [[fibers]] tables' files and points,
// with their tethers.
#include "solver/scene/setup.hpp"

namespace ff {

std::vector<group_init> build_fibers(const scene& sc) {
  if (sc.kind == "torus") return build_torus(sc.torus, sc.grid);
  std::vector<group_init> init;
  for (size_t e = 0; e < sc.fibers.size(); ++e)
    for (auto& g : !sc.fibers[e].points.empty() ? fibers_from_points(sc.fibers[e])
                   : sc.fibers[e].text.empty()  ? read_fiber_file(sc.fibers[e])
                                               : read_fiber_text(sc.fibers[e].text, sc.fibers[e])) {
      g.entry = int(e);
      init.push_back(std::move(g));
    }
  apply_tethers(sc, init);
  std::vector<source_spec> followed = sc.sources;  // (their points exist: refused here)
  find_followed(followed, init);
  return init;
}

}  // namespace ff
