// The scene's keys (private to solver/scene/): each key's type checked against the schema, an
// unknown key refused with the nearest valid one, and a --set override applied to the table.
#pragma once
#include <toml++/toml.h>

#include <string>

#include "solver/scene/scene.hpp"

namespace ff {

// Every key of t (its path prefix + key) is known and of its type; input_error otherwise.
void check_table(const toml::table& t, const std::string& prefix);
// --set a.b=value into root: the value parsed as TOML (numbers, strings, booleans), else a string.
void apply_override(toml::table& root, const std::string& kv);

// An integer key within [lo, hi], checked before it is narrowed to int.
inline int get_int(const toml::table& t, const std::string& dotted, int def, long long lo,
                   long long hi) {
  const toml::node_view<const toml::node> v = t.at_path(dotted);
  if (!v) return def;
  const long long x = *v.value<int64_t>();
  if (x < lo || x > hi)
    throw input_error(dotted + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                      "], got " + std::to_string(x));
  return int(x);
}

template <class T>
inline T get_or(const toml::table& t, const std::string& dotted, T def) {
  const toml::node_view<const toml::node> v = t.at_path(dotted);
  if (!v) return def;
  if constexpr (std::is_same_v<T, std::string>)
    return *v.value<std::string>();
  else
    return *v.value<T>();
}

inline void require(bool ok, const std::string& msg) {
  if (!ok) throw input_error(msg);
}

// The keys of issue 11's scenes (contractile.cpp): t.at_path(key) an activation table (none:
// activation off), named `where` in messages; the [[tethers]] and [flux] of a scene.
activation_spec read_activation(const toml::table& t, const std::string& key,
                                const std::string& where, law_kind law, bool fibers);
void read_tethers(const toml::table& t, scene& sc);
// [[sources]] (sources.cpp) into sc.sources, checked.
void read_sources(const toml::table& t, scene& sc);
void read_flux(const toml::table& t, scene& sc);
// [fluid.body_force] into sc.body_force, checked.
void read_body_force(const toml::table& t, scene& sc);

}  // namespace ff
