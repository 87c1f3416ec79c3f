// The scene's keys: the schema (type and help of each), unknown keys with the nearest valid one,
// types, and --set overrides applied to the parsed table.
#include "solver/scene/scene_keys.hpp"

#include <algorithm>
#include <sstream>

#include "solver/scene/scene.hpp"

namespace ff {

namespace {
// Edits (insert, delete, substitute, swap two neighbours) from a to b: "gird" is 1 from "grid".
std::size_t edit_distance(const std::string& a, const std::string& b) {
  const std::size_t m = b.size() + 1;
  std::vector<std::size_t> d((a.size() + 1) * m);
  for (std::size_t i = 0; i <= a.size(); ++i)
    for (std::size_t j = 0; j <= b.size(); ++j) {
      std::size_t& v = d[i * m + j];
      if (i == 0 || j == 0) {
        v = i + j;
        continue;
      }
      v = std::min({d[(i - 1) * m + j] + 1, d[i * m + j - 1] + 1,
                    d[(i - 1) * m + j - 1] + (a[i - 1] != b[j - 1])});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        v = std::min(v, d[(i - 2) * m + j - 2] + 1);
    }
  return d.back();
}
}  // namespace

std::string nearest(const std::string& name, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t bd = 1000;
  for (const std::string& c : candidates) {
    const std::size_t d = edit_distance(name, c);
    if (d < bd) bd = d, best = c;
  }
  return bd <= 2 && 2 * bd < name.size() ? best : "";
}

namespace {

enum class ktype {
  integer,
  real,
  string,
  boolean,
  points,
  ids,
  pairs,
  triple,
  quad,
  number_or_pairs
};

struct key_info {
  const char* path;  // "fibers[].file" for keys inside [[fibers]] tables
  ktype type;
  const char* help;
};

const key_info schema[] = {
    {"name", ktype::string, "scene name (default: the file's stem); output goes to out/<name>"},
    {"scene", ktype::string,
     "\"torus\" (the paper's test problem) or \"fibers\" (CSV files); default fibers when "
     "there are [[fibers]] tables, else torus"},
    {"grid", ktype::integer, "lattice points per axis N (even, 8 to 1024); h = 1/N"},
    {"steps", ktype::integer, "time steps to run (>= 1)"},
    {"dt", ktype::real, "time step (> 0); default the paper's 2^-12 (64/N)^2"},
    {"beta", ktype::real,
     "implicit-force parameter of (46) (>= 0; 0 = explicit); default dt, with coupling = "
     "\"implicit\" 1"},
    {"kernel", ktype::string,
     "delta function of the paper's interaction: \"cosine\" (40), the default, \"peskin4\", "
     "or \"bspline3\" (cubic B-spline; interaction = \"divfree\" always uses it)"},
    {"interaction", ktype::string,
     "spreading and interpolation: \"paper\" (41)-(42), the default, or \"divfree\" (the curl "
     "of the interpolated vector potential: no volume leak; bspline3 kernel, phases schedule; "
     "docs/volume.md)"},
    {"fluid.rho", ktype::real, "density (> 0), default 1"},
    {"fluid.mu", ktype::real, "viscosity (> 0), default 0.125"},
    {"fluid.body_force.amplitude", ktype::triple,
     "[ax, ay, az]: a force per unit volume f = amplitude cos(2 pi k.x + phase) on the fluid, "
     "added with the fibers' force at (49); default none"},
    {"fluid.body_force.wavenumber", ktype::triple,
     "[kx, ky, kz]: integers (|k| <= grid/2), default [0, 0, 0] (a uniform force)"},
    {"fluid.body_force.phase", ktype::real, "in radians, default 0"},
    {"fluid.convection", ktype::boolean,
     "false: no convection (unsteady Stokes; the phases schedule), default true"},
    {"newton.tol", ktype::real,
     "Newton stop: max residual / h (> 0); default 1e-10 double, 1e-4 float"},
    {"newton.max_iter", ktype::integer,
     "Newton iterations before the step fails (>= 1), default 30"},
    {"newton.fixed_point", ktype::integer,
     "first iterations that may be fixed-point steps X <- X0 + lam f(X), kept while each cuts "
     "the residual 10x (default 3; 0: Newton only)"},
    {"coupling", ktype::string,
     "fiber force and fluid: \"paper\" (44)-(47), the default, or \"implicit\" (the force at "
     "X^{n+1}, by Newton-Krylov with the fluid step in each product; the phases schedule, "
     "in one process or on MPI slabs; docs/implicit.md)"},
    {"implicit.tol", ktype::real,
     "(the [implicit] keys act with coupling = \"implicit\") the stop: the rms mismatch |Z - "
     "X^{n+1}| (Z where the force is taken) / h, "
     "in (0, 1); default 1e-2"},
    {"implicit.rtol", ktype::real,
     "and the mismatch at most this fraction of the paper step's, in (0, 1); default 0.75"},
    {"implicit.guess", ktype::boolean,
     "start each step from the last step's correction (default true; its force rides in the "
     "paper's fluid solve)"},
    {"implicit.max_iter", ktype::integer,
     "Krylov iterations (each a fluid solve) before the step fails (1-1000), default 50"},
    {"implicit.restart", ktype::integer,
     "GMRES restart length (1-100; at most this many fluid fields kept in memory), default 10"},
    {"implicit.beta", ktype::real,
     "a linear preconditioner, the paper's Newton matrix with this beta of (46) as the fluid's "
     "local response (>= 0); default 0: none (docs/implicit.md: it does not pay)"},
    {"torus.major_radius", ktype::real, "R, default 0.25"},
    {"torus.minor_radius", ktype::real,
     "r of the outer layer; default sqrt(2) n R / m (equilibrium pitch)"},
    {"torus.m", ktype::integer, "short (poloidal) turns per fiber, default 3"},
    {"torus.n", ktype::integer, "long (toroidal) turns per fiber, default 1"},
    {"torus.wavenumber", ktype::integer, "bumps of the radius perturbation, default 3"},
    {"torus.amplitude", ktype::real, "relative perturbation eps of the tube radius, default 0.05"},
    {"torus.law", ktype::string, "tension law: \"linear\", \"quadratic\" or \"slack\" (default)"},
    {"torus.stiffness", ktype::real,
     "k of the law (> 0), tension per unit transverse length; default 3400"},
    {"torus.rest_length", ktype::real, "slack law: rest stretch t0 (0 <= t0 < 2), default 0.93"},
    {"torus.layer_gap", ktype::real, "distance between the layers in h, default 0.5"},
    {"torus.spacing", ktype::real, "fiber and point spacing in h, default 0.5"},
    {"torus.relax_time", ktype::real,
     "> 0: first relax the unperturbed torus this long (fluid then set to rest), then add the "
     "bump to the relaxed shape; default 0 (the bump on the approximate equilibrium)"},
    {"torus.activation.period", ktype::real,
     "contractile: > 0, the period of a beat a(t) (rise over contraction, fall over relaxation)"},
    {"torus.activation.contraction", ktype::real, "rise time of a beat (> 0)"},
    {"torus.activation.relaxation", ktype::real,
     "fall time of a beat (> 0; contraction + relaxation <= period)"},
    {"torus.activation.phase", ktype::real,
     "start of the beat, a fraction of the period in [0, 1)"},
    {"torus.activation.table", ktype::pairs,
     "instead of a beat: [[t, a], ...], t increasing, a in [0, 1]; linear between, held beyond"},
    {"torus.activation.rest_shortening", ktype::real,
     "slack law: rest stretch t0 (1 - s a), s in [0, 1]"},
    {"torus.activation.active_stiffness", ktype::real,
     "active tension a k_a t^2 added to the law (k_a >= 0)"},
    {"fibers[].file", ktype::string, "CSV with header fiber,x,y,z (path relative to the scene)"},
    {"fibers[].points", ktype::points,
     "instead of file: the points inline, [[x, y, z], ...] (rows of a fiber consecutive)"},
    {"fibers[].fiber", ktype::ids, "with points: each point's fiber id (default: all 0)"},
    {"fibers[].law", ktype::string, "\"linear\", \"quadratic\" or \"slack\""},
    {"fibers[].stiffness", ktype::real, "k of the law (> 0)"},
    {"fibers[].spacing", ktype::real, "transverse spacing dq of neighbouring fibers (> 0)"},
    {"fibers[].rest_length", ktype::real, "slack law: rest stretch t0 (0 <= t0 < 2)"},
    {"fibers[].closed", ktype::boolean,
     "true (default): closed fibers; false: open ones, >= 2 points, ends with one link"},
    {"fibers[].bending", ktype::real,
     "open fibers: bending stiffness kappa >= 0 (force x length; default 0), energy "
     "kappa / 2 int |X_ss|^2 ds per unit spacing, free ends"},
    {"fibers[].activation.period", ktype::real,
     "contractile: > 0, the period of a beat a(t) (rise over contraction, fall over relaxation)"},
    {"fibers[].activation.contraction", ktype::real, "rise time of a beat (> 0)"},
    {"fibers[].activation.relaxation", ktype::real,
     "fall time of a beat (> 0; contraction + relaxation <= period)"},
    {"fibers[].activation.phase", ktype::real,
     "start of the beat, a fraction of the period in [0, 1)"},
    {"fibers[].activation.table", ktype::pairs,
     "instead of a beat: [[t, a], ...], t increasing, a in [0, 1]; linear between, held beyond"},
    {"fibers[].activation.rest_shortening", ktype::real,
     "slack law: rest stretch t0 (1 - s a), s in [0, 1]"},
    {"fibers[].activation.active_stiffness", ktype::real,
     "active tension a k_a t^2 added to the law (k_a >= 0)"},
    {"fibers[].activation.phase_per_fiber", ktype::real,
     "fiber id i's beat starts at phase + i * this (a travelling wave)"},
    {"tethers[].entry", ktype::integer, "the [[fibers]] table (0-based, default 0)"},
    {"tethers[].fiber", ktype::integer, "the fiber id in it (default: every fiber)"},
    {"tethers[].points", ktype::ids, "point indices of each fiber (default: all)"},
    {"tethers[].stiffness", ktype::real,
     "kappa >= 0: force density -kappa (X - Y), implicit in Newton"},
    {"tethers[].amplitude", ktype::triple,
     "[ax, ay, az]: the anchors move Y = X(0) + a sin(2 pi t / period)"},
    {"tethers[].offset", ktype::triple, "[dx, dy, dz]: the anchors sit this far from X(0)"},
    {"tethers[].period", ktype::real, "of the anchors' motion (> 0 with amplitude)"},
    {"tethers[].implicit", ktype::boolean,
     "true (default): in Newton's Jacobian; false: the force at the predictor X0 (explicit)"},
    {"flux.normal", ktype::string,
     "\"x\", \"y\" or \"z\": diagnostics.csv gets the volume flux flux_<normal> through a plane"},
    {"flux.at", ktype::real,
     "the plane's coordinate in [0, 1): the lattice plane nearest it (default 0)"},
    {"flux.window", ktype::quad,
     "[a0, a1, b0, b1]: only the nodes with the plane's other coordinates (x y, x z or y z) in "
     "this rectangle (default the whole plane)"},
    {"chamber.fibers", ktype::integer,
     "the [[fibers]] table (from 0) of the chamber's closed rings, stacked apex to base in the "
     "order of their fiber ids: diagnostics.csv gets chamber_volume and chamber_pressure"},
    {"sources[].position", ktype::triple,
     "[x, y, z]: where the source makes fluid (spread with the cosine delta_h)"},
    {"sources[].follow", ktype::ids,
     "[I, id, k] instead of position: the source moves with point k (from 0) of fiber id of "
     "[[fibers]] table I, at its X^n each step (its pressure response solved again whenever the "
     "point moved)"},
    {"sources[].offset", ktype::triple,
     "[dx, dy, dz] with follow: the source at the point's X^n plus this (default [0, 0, 0]; "
     "|d| <= 0.5 each: inside a chamber whose wall the point is on)"},
    {"sources[].return_position", ktype::triple,
     "[x, y, z]: where the same rate is taken out again (a source-sink pair; default: a uniform "
     "sink takes a lone source's net rate)"},
    {"sources[].radius", ktype::real,
     "the support's half-width: delta_h (the cosine kernel) widened m = radius / 2h times "
     "(rounded, >= 1; default 0: delta_h's own 2h), its viscous and inertial pressure m^3 and m "
     "times less"},
    {"sources[].strength", ktype::number_or_pairs,
     "Q, volume per unit time (< 0: a sink): a number or a table [[t, Q], ...]"},
    {"sources[].resistance", ktype::real,
     "R > 0: Q = (p_load - p_bar) / R, solved with the projection (p_bar: the fluid pressure "
     "over the source's support), with a load: pressure or windkessel"},
    {"sources[].reference", ktype::string,
     "with a load: what p_bar is against. \"return\" (a pair's default): the pressure over "
     "the return's support, so the law is the same when the pair's roles swap; \"mean\" (a "
     "lone source's, the only one it has): the box's mean pressure"},
    {"sources[].pressure", ktype::number_or_pairs,
     "a reservoir's pressure (against reference's): a number or a table [[t, p], ...]"},
    {"sources[].windkessel", ktype::triple,
     "[R_p, C, R_d]: a 3-element windkessel takes the outflow F = -Q: C dP/dt = F - P / R_d, "
     "p_load = P + R_p F"},
    {"sources[].windkessel_pressure", ktype::real, "the windkessel's P at t = 0 (default 0)"},
    {"sources[].valve", ktype::boolean,
     "true: an ideal valve, forward flow only (Q >= 0 from a reservoir, F >= 0 into a "
     "windkessel); default false"},
};

// A key's path with the index of its [[table]] entry ("fibers[2].file") as the schema has it
// ("fibers[].file").
std::string schema_path(std::string p) {
  const auto open = p.find('['), close = p.find(']');
  if (open != std::string::npos && close != std::string::npos && close > open + 1)
    p.erase(open + 1, close - open - 1);
  return p;
}

const key_info* find_key(const std::string& p) {
  const std::string sp = schema_path(p);
  for (const auto& k : schema)
    if (sp == k.path) return &k;
  return nullptr;
}

// For messages, as --set names it: fibers[2].file -> fibers.2.file, fibers[].file -> fibers.file.
std::string display(std::string p) {
  const auto open = p.find('['), close = p.find(']');
  if (open == std::string::npos || close == std::string::npos) return p;
  const std::string index = p.substr(open + 1, close - open - 1);
  return p.substr(0, open) + (index.empty() ? "" : "." + index) + p.substr(close + 1);
}

[[noreturn]] void unknown_key(const std::string& path) {
  std::vector<std::string> keys;  // every key and every table, as a file or --set writes them
  for (const auto& k : schema) {
    const std::string d = display(k.path);
    keys.push_back(d);
    for (auto dot = d.find('.'); dot != std::string::npos; dot = d.find('.', dot + 1))
      keys.push_back(d.substr(0, dot));
  }
  const std::string shown = display(path), plain = display(schema_path(path));
  std::string msg = "unknown key '" + shown + "'";
  const std::string last =
      shown.substr(shown.rfind('.') == std::string::npos ? 0 : shown.rfind('.') + 1);
  const std::string best = nearest(plain, keys);
  if (shown != last && find_key(last))  // a top-level key after a [table] header
    msg += " ('" + last +
           "' is a top-level key: put it before the file's first [table] or "
           "[[table]], whose keys follow it)";
  else if (!best.empty() && best != plain)  // (with the entry's index, as it was given)
    msg += " (did you mean '" +
           (shown != plain && best.rfind(plain.substr(0, plain.find('.') + 1), 0) == 0
                ? shown.substr(0, shown.find('.', plain.find('.') + 1) + 1) +
                      best.substr(plain.find('.') + 1)
                : best) +
           "'?)";
  throw input_error(msg);
}

void check_type(const std::string& path, const toml::node& v, ktype t) {
  const bool ok = (t == ktype::integer && v.is_integer()) ||
                  (t == ktype::real && (v.is_floating_point() || v.is_integer())) ||
                  (t == ktype::string && v.is_string()) || (t == ktype::boolean && v.is_boolean());
  if (!ok) {
    const char* want = t == ktype::integer   ? "an integer"
                       : t == ktype::real    ? "a number"
                       : t == ktype::boolean ? "true or false"
                       : t == ktype::string  ? "a string"
                                             : "a list";
    throw input_error("key '" + display(path) + "' must be " + want);
  }
}

void check_node(const std::string& path, const toml::node& v) {
  if (const auto* sub = v.as_table()) return check_table(*sub, path + ".");
  if (const auto* arr = v.as_array();
      arr && path != "fibers" && path != "tethers" && path != "sources") {
    const key_info* found = find_key(path);
    if (!found || found->type < ktype::points) unknown_key(path);
    key_info as_pairs{found->path, ktype::pairs, found->help};  // a number's table
    const key_info* k = found->type == ktype::number_or_pairs ? &as_pairs : found;
    const auto numbers = [](const toml::node& e, std::size_t n) {
      const auto* r = e.as_array();
      return r && r->size() == n &&
             std::all_of(r->begin(), r->end(), [](const toml::node& x) { return x.is_number(); });
    };
    const char* want[] = {"an array of [x, y, z] rows", "an array of integers",
                          "an array of [t, a] rows", "[x, y, z] numbers", "four numbers"};
    const int w = int(k->type) - int(ktype::points);
    if ((k->type == ktype::triple && !numbers(v, 3)) || (k->type == ktype::quad && !numbers(v, 4)))
      throw input_error("key '" + display(path) + "' must be " + want[w]);
    const std::size_t n = k->type == ktype::points ? 3 : 2;
    const bool rows = k->type == ktype::points || k->type == ktype::pairs;
    std::size_t i = 0;
    for (const auto& e : *arr) {
      if (rows && !numbers(e, n)) {  // which row, and what it holds
        const auto* r = e.as_array();
        throw input_error("key '" + display(path) + "' must be " + want[w] + " of " +
                          std::to_string(n) + " numbers: row " + std::to_string(i) +
                          (!r               ? " is not a row"
                           : r->size() != n ? " has " + std::to_string(r->size()) + " values"
                                            : " holds a value that is not a number"));
      }
      if (k->type == ktype::ids && !e.is_integer())
        throw input_error("key '" + display(path) + "' must be " + want[w] + ": entry " +
                          std::to_string(i) + " is not an integer");
      ++i;
    }
    return;
  }
  if (const auto* arr = v.as_array()) {
    std::size_t i = 0;
    for (const auto& el : *arr) {
      if (!el.is_table())
        throw input_error("'" + path + "' must be an array of tables ([[" + path + "]])");
      check_table(*el.as_table(), path + "[" + std::to_string(i++) + "].");
    }
    return;
  }
  const key_info* k = find_key(path);
  if (!k) unknown_key(path);
  check_type(path, v, k->type == ktype::number_or_pairs ? ktype::real : k->type);
}

}  // namespace

void check_table(const toml::table& t, const std::string& prefix) {
  for (const auto& [key, v] : t) {
    if (key.str().find('.') != std::string_view::npos)  // "fluid.mu" = 1 is one key, not fluid.mu
      throw input_error("key \"" + std::string(key.str()) +
                        "\" is quoted with a '.' inside: write it unquoted, or as a table");
    const std::string path = prefix + std::string(key.str());
    if (v.is_table() && (path == "fibers" || path == "tethers" || path == "sources"))
      throw input_error("'" + path + "' must be [[" + path +
                        "]] tables, one for each entry: write [[" + path + "]], not [" + path +
                        "]");
    if (v.is_table() && !find_key(path)) {
      bool known_prefix = false;
      for (const auto& k : schema)
        known_prefix |= std::string(k.path).rfind(schema_path(path) + ".", 0) == 0;
      if (!known_prefix) unknown_key(path);
    }
    check_node(path, v);
  }
}

// --set a.b=value: the value is parsed as TOML (numbers, strings, booleans), else a string.
void apply_override(toml::table& root, const std::string& kv) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos || eq == 0)
    throw input_error("--set expects key=value, got '" + kv + "'");
  std::string key = kv.substr(0, eq);
  const std::string value = kv.substr(eq + 1);
  for (char& c : key) c = c == '[' ? '.' : c;  // fibers[0].key, as the messages name it
  key.erase(std::remove(key.begin(), key.end(), ']'), key.end());
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    parsed = toml::table{{"v", value}};
  }
  toml::table* t = &root;
  std::string rest = key;
  for (auto dot = rest.find('.'); dot != std::string::npos; dot = rest.find('.')) {
    const std::string part = rest.substr(0, dot);
    rest = rest.substr(dot + 1);
    if (part == "fibers" || part == "tethers" || part == "sources") {  // fibers.<i>.key
      auto* arr = t->get_as<toml::array>(part);
      const auto dot2 = rest.find('.');
      std::size_t idx = 0;
      try {
        idx = std::stoul(rest.substr(0, dot2));
      } catch (...) {
        throw input_error("--set " + key + ": expected " + part + ".<index>.<key>");
      }
      if (!arr || idx >= arr->size() || dot2 == std::string::npos)
        throw input_error("--set " + key + ": no such [[" + part + "]] entry");
      t = arr->get(idx)->as_table();
      if (!t)
        throw input_error("--set " + key + ": " + part + "[" + std::to_string(idx) +
                          "] is not a table");
      rest = rest.substr(dot2 + 1);
      continue;
    }
    if (!t->contains(part)) t->insert(part, toml::table{});
    t = t->get_as<toml::table>(part);
    if (!t) throw input_error("--set " + key + ": '" + part + "' is not a table");
  }
  t->insert_or_assign(rest, *parsed.get("v"));
}

std::string scene_keys_help() {
  std::ostringstream os;
  for (const auto& k : schema) os << "  " << display(k.path) << ": " << k.help << "\n";
  return os.str();
}

}  // namespace ff
