// Scene parsing and validation: out-of-range values are refused (the keys and their types:
// scene_keys.cpp).
#include "solver/scene/scene.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "solver/scene/scene_keys.hpp"

namespace ff {
namespace {
law_kind parse_law(const std::string& s, const std::string& where) {
  if (s == "linear") return law_kind::linear;
  if (s == "quadratic") return law_kind::quadratic;
  if (s == "slack") return law_kind::slack;
  throw input_error(where + ": unknown law '" + s + "' (linear, quadratic, slack)");
}

void check_law(law_kind law, double k, double t0, const std::string& where) {
  require(std::isfinite(k) && k > 0, where + ".stiffness must be > 0");
  require(law != law_kind::slack || (t0 >= 0 && t0 < 2), where + ".rest_length must be in [0, 2)");
}

void read_torus(const toml::table& t, torus_spec& s) {
  s.major_radius = get_or(t, "torus.major_radius", s.major_radius);
  s.minor_radius = get_or(t, "torus.minor_radius", s.minor_radius);
  s.m = get_int(t, "torus.m", s.m, 1, 1000);
  s.n = get_int(t, "torus.n", s.n, 1, 1000);
  s.wavenumber = get_int(t, "torus.wavenumber", s.wavenumber, 0, 1000);
  s.amplitude = get_or(t, "torus.amplitude", s.amplitude);
  s.law = parse_law(get_or<std::string>(t, "torus.law", "slack"), "torus.law");
  s.stiffness = get_or(t, "torus.stiffness", s.stiffness);
  s.rest_length = get_or(t, "torus.rest_length", s.rest_length);
  s.layer_gap = get_or(t, "torus.layer_gap", s.layer_gap);
  s.spacing = get_or(t, "torus.spacing", s.spacing);
  s.relax_time = get_or(t, "torus.relax_time", s.relax_time);
  require(std::isfinite(s.relax_time) && s.relax_time >= 0, "torus.relax_time must be >= 0");
  require(s.major_radius > 0 && s.major_radius < 0.5, "torus.major_radius must be in (0, 0.5)");
  require(s.m >= 1 && s.n >= 1, "torus.m and torus.n must be >= 1");
  if (s.minor_radius == 0) s.minor_radius = std::sqrt(2.0) * s.n * s.major_radius / s.m;
  require(s.minor_radius > 0 && s.minor_radius < s.major_radius,
          "torus.minor_radius must be in (0, major_radius)");
  require(s.wavenumber >= 0, "torus.wavenumber must be >= 0");
  require(s.amplitude >= 0 && s.amplitude < 0.5, "torus.amplitude must be in [0, 0.5)");
  require(s.layer_gap >= 0, "torus.layer_gap must be >= 0");
  require(s.spacing > 0.05 && s.spacing <= 4, "torus.spacing must be in (0.05, 4]");
  require(s.law == law_kind::slack || !t.at_path("torus.rest_length"),
          "torus.rest_length acts only with law = \"slack\" (linear and quadratic have none)");
  check_law(s.law, s.stiffness, s.rest_length, "torus");
  s.activation = read_activation(t, "torus.activation", "torus.activation", s.law, false);
}

// fibers[i].points = [[x, y, z], ...] and fiber = [id, ...] (types checked by check_node).
void read_points(const toml::table& ft, const std::string& where, fiber_file_spec& f) {
  f.file = where + ".points";
  for (const auto& row : *ft.get_as<toml::array>("points"))
    for (const auto& x : *row.as_array()) f.points.push_back(x.value<double>().value_or(NAN));
  require(!f.points.empty(), where + ": points is empty (no fibers)");
  if (const auto* ids = ft.get_as<toml::array>("fiber")) {
    for (const auto& id : *ids) f.ids.push_back(long(id.value<std::int64_t>().value_or(-1)));
    require(f.ids.size() * 3 == f.points.size(),
            where + ": 'fiber' has " + std::to_string(f.ids.size()) + " ids for " +
                std::to_string(f.points.size() / 3) + " points");
  }
}

void read_fibers(const toml::table& t, const std::filesystem::path& dir, scene& sc,
                 const std::vector<std::string>* texts) {
  const auto* arr = t.get_as<toml::array>("fibers");  // none: the fluid alone
  if (t.contains("fibers"))
    require(arr, "'fibers' must be [[fibers]] tables (an array of tables), not a [fibers] table");
  for (std::size_t i = 0; arr && i < arr->size(); ++i) {
    const auto& ft = *arr->get(i)->as_table();
    const std::string where = "fibers[" + std::to_string(i) + "]";
    fiber_file_spec f;
    require(ft.contains("file") != ft.contains("points"),
            where + (ft.contains("file") ? ": give file or points, not both"
                                         : ": missing key 'file' (or points)"));
    if (ft.contains("points")) {
      read_points(ft, where, f);
    } else {
      require(!ft.contains("fiber"), where + ": 'fiber' goes with points, not file");
      std::filesystem::path p = get_or<std::string>(ft, "file", "");
      f.file = (p.is_absolute() ? p : dir / p).string();
      if (texts) {  // a checkpoint's copy of the file, as it was read then
        require(i < texts->size(), where + ": the checkpoint holds no copy of its file");
        f.text = (*texts)[i];
      } else {
        const std::string bad = unreadable_file(f.file, "fiber");
        require(bad.empty(), where + ": file " + bad);
        std::ifstream in(f.file, std::ios::binary);
        f.text.assign((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        require(in || in.eof(), where + ": file '" + f.file + "' cannot be read");
      }
    }
    require(ft.contains("law") && ft.contains("stiffness") && ft.contains("spacing"),
            where + ": needs keys law, stiffness and spacing");
    f.law = parse_law(get_or<std::string>(ft, "law", ""), where + ".law");
    f.stiffness = get_or(ft, "stiffness", 0.0);
    f.spacing = get_or(ft, "spacing", 0.0);
    f.rest_length = get_or(ft, "rest_length", 0.0);
    require(f.law != law_kind::slack || ft.contains("rest_length"),
            where + ": the slack law needs rest_length");
    require(f.law == law_kind::slack || !ft.contains("rest_length"),
            where + ".rest_length acts only with law = \"slack\" (linear and quadratic have none)");
    require(std::isfinite(f.spacing) && f.spacing > 0, where + ".spacing must be > 0");
    check_law(f.law, f.stiffness, f.rest_length, where);
    f.closed = get_or(ft, "closed", true);
    f.bending = get_or(ft, "bending", 0.0);
    require(std::isfinite(f.bending) && f.bending >= 0, where + ".bending must be >= 0");
    require(f.bending == 0 || !f.closed,
            where + ".bending acts on open fibers only (closed = false)");
    f.activation = read_activation(ft, "activation", where + ".activation", f.law, true);
    sc.fibers.push_back(f);
  }
}

void read_coupling(const toml::table& t, scene& sc) {
  const std::string c = get_or<std::string>(t, "coupling", "paper");
  require(c == "paper" || c == "implicit", "unknown coupling '" + c + "' (paper, implicit)");
  sc.coupling = c == "paper" ? coupling_kind::paper : coupling_kind::implicit;
  implicit_config& im = sc.implicit;
  im.tol = get_or(t, "implicit.tol", im.tol);
  require(std::isfinite(im.tol) && im.tol > 0 && im.tol < 1, "implicit.tol must be in (0, 1)");
  im.rtol = get_or(t, "implicit.rtol", im.rtol);
  require(std::isfinite(im.rtol) && im.rtol > 0 && im.rtol < 1, "implicit.rtol must be in (0, 1)");
  im.guess = get_or(t, "implicit.guess", im.guess);
  im.max_iter = get_int(t, "implicit.max_iter", im.max_iter, 1, 1000);
  im.restart = get_int(t, "implicit.restart", im.restart, 1, 100);
  im.beta = get_or(t, "implicit.beta", im.beta);
  require(std::isfinite(im.beta) && im.beta >= 0, "implicit.beta must be >= 0");
}

void read_top(const toml::table& t, scene& sc) {
  sc.kind = get_or<std::string>(t, "scene", t.contains("fibers") ? "fibers" : "torus");
  require(sc.kind == "torus" || sc.kind == "fibers",
          "unknown scene '" + sc.kind + "' (torus, fibers)");
  sc.grid = get_int(t, "grid", sc.grid, -1000000000, 1000000000);
  require(sc.grid >= 8 && sc.grid % 2 == 0,
          "grid must be even and >= 8, got " + std::to_string(sc.grid));
  require(sc.grid <= 1024, "grid must be <= 1024, got " + std::to_string(sc.grid));
  sc.steps = get_int(t, "steps", sc.steps, 1, 1000000000);
  require(sc.steps >= 1, "steps must be >= 1");
  sc.dt = get_or(t, "dt", 0.0);
  require(!t.contains("dt") || (std::isfinite(sc.dt) && sc.dt > 0), "dt must be > 0");
  sc.beta = get_or(t, "beta", -1.0);
  require(!t.contains("beta") || (std::isfinite(sc.beta) && sc.beta >= 0), "beta must be >= 0");
  const std::string in = get_or<std::string>(t, "interaction", "paper");
  require(in == "paper" || in == "divfree", "unknown interaction '" + in + "' (paper, divfree)");
  sc.interaction = in == "paper" ? interaction_kind::paper : interaction_kind::divfree;
  const std::string k = get_or<std::string>(t, "kernel", "cosine");
  require(k == "cosine" || k == "peskin4" || k == "bspline3",
          "unknown kernel '" + k + "' (cosine, peskin4, bspline3)");
  sc.kernel = k == "cosine"    ? kernel_kind::cosine
              : k == "peskin4" ? kernel_kind::peskin4
                               : kernel_kind::bspline3;
  // the divergence-free pair's velocity is the interpolant's curl: second order only with the
  // B-spline's constant second moment, so it takes that kernel whatever `kernel` says
  if (sc.interaction == interaction_kind::divfree) sc.kernel = kernel_kind::bspline3;
  sc.rho = get_or(t, "fluid.rho", sc.rho);
  sc.mu = get_or(t, "fluid.mu", sc.mu);
  sc.convection = get_or(t, "fluid.convection", sc.convection);
  require(std::isfinite(sc.rho) && sc.rho > 0, "fluid.rho must be > 0");
  require(std::isfinite(sc.mu) && sc.mu > 0, "fluid.mu must be > 0");
  read_body_force(t, sc);
  sc.newton_tol = get_or(t, "newton.tol", 0.0);
  require(!t.at_path("newton.tol") || sc.newton_tol > 0, "newton.tol must be > 0");
  sc.newton_max_iter = get_int(t, "newton.max_iter", sc.newton_max_iter, 1, 1000);
  require(sc.newton_max_iter >= 1, "newton.max_iter must be >= 1");
  sc.newton_fixed_point = get_int(t, "newton.fixed_point", sc.newton_fixed_point, 0, 1000);
  read_coupling(t, sc);
}

scene scene_from_table(const toml::table& t, const std::string& stem,
                       const std::filesystem::path& dir,
                       const std::vector<std::string>* texts = nullptr) {
  check_table(t, "");
  scene sc;
  sc.name = get_or<std::string>(t, "name", stem);
  require(!sc.name.empty() && sc.name.find('/') == std::string::npos, "name must be a plain word");
  read_top(t, sc);
  if (sc.kind == "torus")
    read_torus(t, sc.torus);
  else
    read_fibers(t, dir, sc, texts);
  if (sc.kind == "torus")
    require(!t.contains("fibers"), "a torus scene takes no [[fibers]] tables");
  else
    require(!t.contains("torus"), "a fibers scene takes no [torus] table");
  read_tethers(t, sc);
  read_sources(t, sc);
  read_flux(t, sc);
  return sc;
}

}  // namespace

std::string one_line(const std::string& message) {
  std::string out;
  for (const char c : message) {
    const auto b = static_cast<unsigned char>(c);
    if (b >= 0x20 && b != 0x7f) {
      out += c;
    } else {
      const char hex[] = "0123456789abcdef";
      out += {'\\', 'x', hex[b >> 4], hex[b & 15]};
    }
  }
  return out;
}

std::string unreadable_file(const std::string& path, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (fs::is_regular_file(st)) return "";
  const std::string p = "'" + path + "'";
  if (fs::is_directory(st)) return p + " is a directory, not a " + what + " file";
  return fs::exists(st) ? p + " is not a regular file" : p + " not found";
}

scene load_scene(const std::string& path, const std::vector<std::string>& overrides) {
  const std::string bad = unreadable_file(path, "scene");
  if (!bad.empty()) throw input_error("scene file " + bad);
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in && !in.eof()) throw input_error("scene file '" + path + "' cannot be read");
  return scene_from_text(text, path, overrides);
}

scene scene_from_text(const std::string& text, const std::string& path,
                      const std::vector<std::string>& overrides,
                      const std::vector<std::string>* fiber_texts) {
  namespace fs = std::filesystem;
  toml::table t;
  try {
    t = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << path << ":" << e.source().begin.line << ": " << e.description();
    throw input_error(os.str());
  }
  // The file's own coupling: a --set coupling=paper may switch off a scene's implicit coupling,
  // keeping its [implicit] keys; a scene of the paper's coupling may not have them.
  const bool file_implicit = t["coupling"].value_or(std::string()) == "implicit";
  for (const auto& kv : overrides) apply_override(t, kv);
  const fs::path dir = path.empty() ? fs::current_path() : fs::absolute(path).parent_path();
  scene sc = scene_from_table(t, fs::path(path).stem().string(), dir, fiber_texts);
  sc.text = text;
  require(sc.coupling == coupling_kind::implicit || file_implicit || !t.contains("implicit"),
          "the [implicit] keys act only with coupling = \"implicit\" (this scene's coupling is "
          "\"paper\"): set coupling = \"implicit\" or drop them");
  return sc;
}

scene builtin_torus(int grid) {
  toml::table t{{"scene", "torus"}, {"grid", grid}};
  return scene_from_table(t, "torus", ".");
}

const char* law_name(law_kind k) {
  return k == law_kind::linear ? "linear" : k == law_kind::quadratic ? "quadratic" : "slack";
}
const char* interaction_name(interaction_kind k) {
  return k == interaction_kind::paper ? "paper" : "divfree";
}
const char* kernel_name(kernel_kind k) {
  return k == kernel_kind::cosine ? "cosine" : k == kernel_kind::peskin4 ? "peskin4" : "bspline3";
}

}  // namespace ff
