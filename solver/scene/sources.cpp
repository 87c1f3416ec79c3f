// [[sources]]: point sources and sinks of the fluid, their strengths and loads, checked.
#include <cmath>

#include "solver/scene/scene_keys.hpp"
#include "solver/scene/setup.hpp"

namespace ff {

namespace {

// A key that is a number or a table [[t, value], ...] (t increasing): into x or (t, v).
void number_or_table(const toml::table& tt, const std::string& key, const std::string& where,
                     double& x, std::vector<double>& t, std::vector<double>& v) {
  const toml::node* n = tt.get(key);
  if (!n) return;
  if (const auto* rows = n->as_array()) {
    for (const auto& r : *rows) {
      const auto& p = *r.as_array();
      t.push_back(p[0].value<double>().value_or(NAN)),
          v.push_back(p[1].value<double>().value_or(NAN));
      const std::size_t i = t.size() - 1;
      require(std::isfinite(t[i]) && std::isfinite(v[i]) && std::abs(v[i]) <= 1e12,
              where + "." + key + ": row " + std::to_string(i) + " needs a finite t and value");
      require(i == 0 || t[i] > t[i - 1], where + "." + key + " is out of order at row " +
                                             std::to_string(i) + " (t must increase)");
    }
    require(!t.empty(), where + "." + key + " is empty");
    return;
  }
  x = *n->value<double>();
  require(std::isfinite(x) && std::abs(x) <= 1e12, where + "." + key + " must be finite");
}

void triple(const toml::table& tt, const char* key, const std::string& where, double* out) {
  const auto* a = tt.get_as<toml::array>(key);
  for (int c = 0; c < 3; ++c) {
    out[c] = a->get(c)->value<double>().value_or(NAN);
    require(std::isfinite(out[c]) && std::abs(out[c]) <= 1000,
            where + "." + key + " must be finite, |x| <= 1000");
  }
}

}  // namespace

double source_spec::given(double time) const { return t.empty() ? strength : table_at(t, q, time); }
double source_spec::reservoir(double time) const {
  return pt.empty() ? pressure : table_at(pt, pp, time);
}

void read_sources(const toml::table& t, scene& sc) {
  if (t.contains("chamber")) {  // [chamber] fibers = I: its rings, apex to base by fiber id
    require(sc.kind == "fibers", "[chamber] is a [[fibers]] table's, in a fibers scene");
    require(t.at_path("chamber.fibers").is_integer(),
            "[chamber] needs fibers = I ([[fibers]] table I)");
    sc.chamber = get_int(t, "chamber.fibers", -1, 0, 1 << 20);
    require(sc.chamber < int(sc.fibers.size()),
            "chamber.fibers: no [[fibers]] table " + std::to_string(sc.chamber));
    require(sc.fibers[sc.chamber].closed,
            "chamber.fibers: the chamber's rings must be closed fibers");
  }
  const auto* arr = t.get_as<toml::array>("sources");
  if (!arr) return;
  require(sc.kind == "fibers",
          "[[sources]] go in a fibers scene (scene = \"fibers\"), not the torus");
  require(arr->size() <= 16, "at most 16 [[sources]]");
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const auto& tt = *arr->get(i)->as_table();
    const std::string where = "sources[" + std::to_string(i) + "]";
    source_spec s;
    require(tt.contains("position") != tt.contains("follow"),
            where + ": needs key position = [x, y, z] or follow = [I, id, k], one of them");
    if (tt.contains("position")) triple(tt, "position", where, s.position);
    if (const auto* f = tt.get_as<toml::array>("follow")) {
      require(f->size() == 3, where +
                                  ".follow = [I, id, k]: a [[fibers]] table, a fiber id in "
                                  "it and a point of that fiber (from 0)");
      long v[3];
      for (int c = 0; c < 3; ++c) v[c] = long(f->get(c)->value<int64_t>().value_or(-1));
      require(v[0] >= 0 && v[0] < long(sc.fibers.size()),
              where + ".follow: no [[fibers]] table " + std::to_string(v[0]));
      require(v[1] >= 0 && v[2] >= 0, where + ".follow: a fiber id and a point index >= 0");
      s.follow = {int(v[0]), v[1], v[2]};
    }
    require(!tt.contains("offset") || s.moves(),
            where + ".offset goes with follow (a fixed source's position says where it is)");
    if (tt.contains("offset")) triple(tt, "offset", where, s.offset);
    for (int c = 0; c < 3; ++c)
      require(std::abs(s.offset[c]) <= 0.5, where + ".offset must be within [-0.5, 0.5] each");
    if ((s.paired = tt.contains("return_position")))
      triple(tt, "return_position", where, s.return_position);
    s.radius = get_or(tt, "radius", 0.0);
    require(std::isfinite(s.radius) && s.radius >= 0 && s.radius <= 0.25,
            where + ".radius must be in [0, 0.25]");
    const bool given = tt.contains("strength"), load = tt.contains("resistance");
    require(given != load, where + ": give its strength, or a resistance and a load, not both");
    number_or_table(tt, "strength", where, s.strength, s.t, s.q);
    if (load) {
      s.resistance = get_or(tt, "resistance", 0.0);
      require(std::isfinite(s.resistance) && s.resistance > 0 && s.resistance <= 1e12,
              where + ".resistance must be > 0");
      const bool res = tt.contains("pressure"), wk = tt.contains("windkessel");
      require(res != wk, where +
                             ": a resistance needs one load: pressure (a reservoir) or "
                             "windkessel = [R_p, C, R_d]");
      number_or_table(tt, "pressure", where, s.pressure, s.pt, s.pp);
      if (wk) {
        triple(tt, "windkessel", where, s.windkessel);
        require(s.windkessel[0] >= 0 && s.windkessel[1] > 0 && s.windkessel[2] > 0,
                where + ".windkessel = [R_p, C, R_d] needs R_p >= 0, C > 0, R_d > 0");
        s.windkessel_pressure = get_or(tt, "windkessel_pressure", 0.0);
        require(std::isfinite(s.windkessel_pressure),
                where + ".windkessel_pressure must be finite");
      }
      s.valve = get_or(tt, "valve", false);
      const std::string ref = get_or(tt, "reference", std::string(s.paired ? "return" : "mean"));
      require(ref == "return" || ref == "mean",
              where + ".reference must be \"return\" or \"mean\", not \"" + ref + "\"");
      require(ref == "mean" || s.paired,
              where +
                  ".reference = \"return\" needs a return_position (a lone source's "
                  "pressure is against the box's mean)");
      s.against_return = ref == "return";
    } else {
      require(!tt.contains("valve") && !tt.contains("pressure") && !tt.contains("windkessel") &&
                  !tt.contains("reference"),
              where + ": valve, pressure, windkessel and reference go with a resistance");
    }
    require(!tt.contains("windkessel_pressure") || s.has_windkessel(),
            where + ".windkessel_pressure goes with windkessel");
    sc.sources.push_back(s);
  }
}

// Each following source's point (source_spec::follow) as the solver's group and fiber;
// input_error where its table has no such fiber or point.
void find_followed(std::vector<source_spec>& src, const std::vector<group_init>& init) {
  for (std::size_t j = 0; j < src.size(); ++j) {
    source_spec& s = src[j];
    if (!s.moves()) continue;
    for (int g = 0; g < int(init.size()) && s.follow_group < 0; ++g)
      for (int l = 0; init[g].entry == s.follow.table && l < int(init[g].ids.size()); ++l)
        if (init[g].ids[l] == s.follow.fiber) s.follow_group = g, s.follow_fiber = l;
    const std::string where = "sources[" + std::to_string(j) + "].follow: ";
    if (s.follow_group < 0)
      throw input_error(where + "[[fibers]] table " + std::to_string(s.follow.table) +
                        " has no fiber id " + std::to_string(s.follow.fiber));
    const int np = init[s.follow_group].np;
    if (s.follow.point >= np)
      throw input_error(where + "fiber " + std::to_string(s.follow.fiber) + " of table " +
                        std::to_string(s.follow.table) + " has points 0 to " +
                        std::to_string(np - 1) + ", not " + std::to_string(s.follow.point));
  }
}

}  // namespace ff
