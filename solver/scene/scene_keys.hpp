// The scene's keys (private to solver/scene/): each key's type checked against the schema, an
// unknown key refused with the nearest valid one, and a --set override applied to the table.
#pragma once
#include <toml++/toml.h>

#include <string>

namespace ff {

// Every key of t (its path prefix + key) is known and of its type; input_error otherwise.
void check_table(const toml::table& t, const std::string& prefix);
// --set a.b=value into root: the value parsed as TOML (numbers, strings, booleans), else a string.
void apply_override(toml::table& root, const std::string& kv);

}  // namespace ff
