// Contractile fibers' activation a(t), tethers and the flux plane: their keys and checks.
#include <cmath>

#include "solver/scene/scene_keys.hpp"
#include "solver/scene/setup.hpp"

namespace ff {

double activation_spec::value(double time) const {
  if (period > 0) {  // a beat: (1 - cos) / 2 up over `contraction`, back down over `relaxation`
    double tau = std::fmod(time / period - phase, 1.0);
    if (tau < 0) tau += 1;
    tau *= period;
    const double pi = 3.141592653589793;
    if (tau < contraction) return 0.5 * (1 - std::cos(pi * tau / contraction));
    if (tau < contraction + relaxation)
      return 0.5 * (1 + std::cos(pi * (tau - contraction) / relaxation));
    return 0;
  }
  return t.empty() ? 0 : table_at(t, a, time);
}

double activation_spec::rate(double time) const {
  if (period > 0) {
    double tau = std::fmod(time / period - phase, 1.0);
    if (tau < 0) tau += 1;
    tau *= period;
    const double pi = 3.141592653589793;
    if (tau < contraction) return 0.5 * pi / contraction * std::sin(pi * tau / contraction);
    if (tau < contraction + relaxation)
      return -0.5 * pi / relaxation * std::sin(pi * (tau - contraction) / relaxation);
    return 0;
  }
  for (std::size_t i = 1; i < t.size(); ++i)
    if (time > t[i - 1] && time <= t[i]) return (a[i] - a[i - 1]) / (t[i] - t[i - 1]);
  return 0;
}

double table_at(const std::vector<double>& t, const std::vector<double>& v, double time) {
  if (time <= t.front()) return v.front();
  for (std::size_t i = 1; i < t.size(); ++i)
    if (time <= t[i]) return v[i - 1] + (v[i] - v[i - 1]) * (time - t[i - 1]) / (t[i] - t[i - 1]);
  return v.back();
}

namespace {

void read_table(const toml::array& rows, const std::string& where, activation_spec& s) {
  for (const auto& r : rows) {
    const auto& p = *r.as_array();
    s.t.push_back(p[0].value<double>().value_or(NAN));
    s.a.push_back(p[1].value<double>().value_or(NAN));
    const size_t i = s.t.size() - 1;
    require(std::isfinite(s.t[i]) && std::isfinite(s.a[i]) && s.a[i] >= 0 && s.a[i] <= 1,
            where + ".table: row " + std::to_string(i) + " needs a finite t and a in [0, 1]");
    if (i > 0 && !(s.t[i] > s.t[i - 1]))  // (the message only then: it reads row i - 1)
      throw input_error(where + ".table is out of order: t = " + std::to_string(s.t[i]) + " (row " +
                        std::to_string(i) + ") after t = " + std::to_string(s.t[i - 1]));
  }
  require(!s.t.empty(), where + ".table is empty");
}

void check_beat(const activation_spec& s, const std::string& where) {
  require(std::isfinite(s.period) && s.period > 0, where + ".period must be > 0");
  require(std::isfinite(s.contraction) && s.contraction > 0, where + ".contraction must be > 0");
  require(std::isfinite(s.relaxation) && s.relaxation > 0, where + ".relaxation must be > 0");
  require(s.contraction + s.relaxation <= s.period,
          where + ": contraction + relaxation must be <= period");
  require(std::isfinite(s.phase) && s.phase >= 0 && s.phase < 1,
          where + ".phase must be in [0, 1)");
}

}  // namespace

activation_spec read_activation(const toml::table& t, const std::string& key,
                                const std::string& where, law_kind law, bool fibers) {
  activation_spec s;
  const auto* at = t.at_path(key).as_table();
  if (!at) return s;
  const bool beat = at->contains("period"), table = at->contains("table");
  require(beat != table,
          where + (beat ? ": give period or table, not both"
                        : ": needs a beat (period, contraction, relaxation) or a table"));
  if (beat) {
    s.period = get_or(*at, "period", 0.0);
    s.contraction = get_or(*at, "contraction", 0.0);
    s.relaxation = get_or(*at, "relaxation", 0.0);
    s.phase = get_or(*at, "phase", 0.0);
    check_beat(s, where);
  } else {
    require(!at->contains("contraction") && !at->contains("relaxation") && !at->contains("phase"),
            where + ": contraction, relaxation and phase go with period, not table");
    read_table(*at->get_as<toml::array>("table"), where, s);
  }
  s.rest_shortening = get_or(*at, "rest_shortening", 0.0);
  s.active_stiffness = get_or(*at, "active_stiffness", 0.0);
  s.phase_per_fiber = get_or(*at, "phase_per_fiber", 0.0);
  require(!at->contains("phase_per_fiber") || fibers,
          where + ".phase_per_fiber is for fibers scenes");
  require(!at->contains("phase_per_fiber") || beat,
          where + ".phase_per_fiber goes with a beat (period)");
  require(std::abs(s.phase_per_fiber) <= 1e6, where + ".phase_per_fiber must be in [-1e6, 1e6]");
  require(std::isfinite(s.rest_shortening) && s.rest_shortening >= 0 && s.rest_shortening <= 1,
          where + ".rest_shortening must be in [0, 1]");
  require(s.rest_shortening == 0 || law == law_kind::slack,
          where + ".rest_shortening needs the slack law (the others have no rest stretch)");
  require(s.active_stiffness >= 0 && s.active_stiffness <= 1e30,
          where + ".active_stiffness must be in [0, 1e30]");
  require(s.rest_shortening > 0 || s.active_stiffness > 0,
          where + ": needs rest_shortening or active_stiffness (else it does nothing)");
  return s;
}

void read_tethers(const toml::table& t, scene& sc) {
  const auto* arr = t.get_as<toml::array>("tethers");
  if (!arr) return;
  require(sc.kind == "fibers", "[[tethers]] hold the fibers of a fibers scene, not the torus");
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const auto& tt = *arr->get(i)->as_table();
    const std::string where = "tethers[" + std::to_string(i) + "]";
    tether_spec s;
    s.entry = get_int(tt, "entry", 0, 0, 1 << 30);
    require(s.entry < int(sc.fibers.size()), where + ".entry: no [[fibers]] table " +
                                                 std::to_string(s.entry) + " (the scene has " +
                                                 std::to_string(sc.fibers.size()) + ")");
    if (tt.contains("fiber")) {  // a fiber id: any integer >= 0, as in the files
      s.fiber = long(*tt.get("fiber")->value<std::int64_t>());
      require(s.fiber >= 0, where + ".fiber must be >= 0");
    }
    if (const auto* pts = tt.get_as<toml::array>("points"))
      for (const auto& p : *pts) {
        s.points.push_back(long(p.value<std::int64_t>().value_or(-1)));
        require(s.points.back() >= 0,
                where + ".points: index " + std::to_string(s.points.back()) + " is negative");
      }
    require(tt.contains("stiffness"), where + ": needs key stiffness");
    s.stiffness = get_or(tt, "stiffness", 0.0);
    require(std::isfinite(s.stiffness) && s.stiffness >= 0, where + ".stiffness must be >= 0");
    require(s.stiffness <= 1e30, where + ".stiffness must be <= 1e30 (float holds it)");
    if (const auto* am = tt.get_as<toml::array>("amplitude"))
      for (int c = 0; c < 3; ++c) s.amplitude[c] = am->get(c)->value<double>().value_or(NAN);
    if (const auto* of = tt.get_as<toml::array>("offset"))
      for (int c = 0; c < 3; ++c) s.offset[c] = of->get(c)->value<double>().value_or(NAN);
    for (int c = 0; c < 3; ++c)
      require(std::abs(s.offset[c]) <= 10, where + ".offset must be finite, |offset| <= 10");
    s.period = get_or(tt, "period", 0.0);
    for (int c = 0; c < 3; ++c)
      require(std::abs(s.amplitude[c]) <= 10, where + ".amplitude must be finite, |a| <= 10");
    require(tt.contains("amplitude") == tt.contains("period"),
            where + ": amplitude and period go together");
    require(std::isfinite(s.period) && s.period >= 0 && (!tt.contains("period") || s.period > 0),
            where + ".period must be > 0");
    s.implicit = get_or(tt, "implicit", true);
    require(sc.tethers.empty() || sc.tethers[0].implicit == s.implicit,
            where + ".implicit: every tether of a scene must say the same");
    sc.tethers.push_back(s);
  }
}

void apply_tether(const tether_spec& s, const std::string& where, group_init& g, bool& found) {
  for (int l = 0; l < g.nf; ++l) {
    if (s.fiber >= 0 && g.ids[l] != s.fiber) continue;
    found = true;
    if (g.kappa.empty()) {
      g.kappa.assign(size_t(g.np) * g.nf, 0.0), g.period.assign(g.kappa.size(), 0.0);
      g.amp.assign(3 * g.kappa.size(), 0.0), g.offset = g.amp;
    }
    const auto hold = [&](long k) {
      require(k < g.np, where + ".points: index " + std::to_string(k) + " out of range (fiber " +
                            std::to_string(g.ids[l]) + " has " + std::to_string(g.np) + " points)");
      const size_t q = size_t(k) * g.nf + l;
      g.kappa[q] = s.stiffness, g.period[q] = s.period;
      for (int c = 0; c < 3; ++c)
        g.amp[3 * q + c] = s.amplitude[c], g.offset[3 * q + c] = s.offset[c];
    };
    if (s.points.empty())
      for (long k = 0; k < g.np; ++k) hold(k);
    for (long k : s.points) hold(k);
  }
}

void apply_tethers(const scene& sc, std::vector<group_init>& init) {
  for (size_t i = 0; i < sc.tethers.size(); ++i) {
    const tether_spec& s = sc.tethers[i];
    const std::string where = "tethers[" + std::to_string(i) + "]";
    bool found = false;
    for (auto& g : init)
      if (g.entry == s.entry) apply_tether(s, where, g, found), g.explicit_tethers = !s.implicit;
    require(found, where + ".fiber: no fiber " + std::to_string(s.fiber) + " in fibers[" +
                       std::to_string(s.entry) + "]");
  }
}

void read_body_force(const toml::table& t, scene& sc) {
  if (!t.at_path("fluid.body_force")) return;
  body_force_spec& b = sc.body_force;
  const auto triple = [&](const char* key, double* out) {
    if (const auto* a = t.at_path(std::string("fluid.body_force.") + key).as_array())
      for (int c = 0; c < 3; ++c) out[c] = a->get(c)->value<double>().value_or(NAN);
  };
  triple("amplitude", b.amplitude);
  for (double a : b.amplitude)
    require(std::isfinite(a) && std::abs(a) <= 1e12,
            "fluid.body_force.amplitude must be 3 finite numbers");
  require(b.on(), "fluid.body_force.amplitude is zero: give [ax, ay, az], or drop the table");
  double k[3] = {0, 0, 0};
  triple("wavenumber", k);
  for (int c = 0; c < 3; ++c) {
    require(std::isfinite(k[c]) && k[c] == std::round(k[c]) && std::abs(k[c]) <= sc.grid / 2,
            "fluid.body_force.wavenumber must be 3 integers, each |k| <= grid/2 = " +
                std::to_string(sc.grid / 2));
    b.wavenumber[c] = int(k[c]);
  }
  b.phase = get_or(t, "fluid.body_force.phase", 0.0);
  require(std::isfinite(b.phase), "fluid.body_force.phase must be finite");
}

void read_flux(const toml::table& t, scene& sc) {
  if (!t.contains("flux")) return;
  const std::string n = get_or<std::string>(t, "flux.normal", "");
  require(n == "x" || n == "y" || n == "z", "flux.normal must be \"x\", \"y\" or \"z\"");
  sc.flux.normal = n[0] - 'x';
  const double at = get_or(t, "flux.at", 0.0);
  require(std::isfinite(at) && at >= 0 && at < 1, "flux.at must be in [0, 1)");
  sc.flux.plane = int(std::lround(at * sc.grid)) % sc.grid;
  if (const auto* w = t.at_path("flux.window").as_array()) {
    for (int c = 0; c < 4; ++c) sc.flux.window[c] = w->get(c)->value<double>().value_or(NAN);
    const double* b = sc.flux.window;
    require(b[0] >= 0 && b[0] < b[1] && b[1] <= 1 && b[2] >= 0 && b[2] < b[3] && b[3] <= 1,
            "flux.window must be [a0, a1, b0, b1] with 0 <= a0 < a1 <= 1, 0 <= b0 < b1 <= 1");
    const auto nodes = [&](double lo, double hi) {  // lattice nodes i / grid in [lo, hi)
      return std::ceil(hi * sc.grid - 1e-9) - std::ceil(lo * sc.grid - 1e-9);
    };
    require(nodes(b[0], b[1]) >= 1 && nodes(b[2], b[3]) >= 1,
            "flux.window holds no lattice node at grid " + std::to_string(sc.grid));
  }
}

}  // namespace ff
