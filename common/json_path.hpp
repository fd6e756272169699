#pragma once
// Reading a value at a path of object keys out of a JSON document that may
// lack it: a run without FEM has no FEM numbers, one made before the verdict
// has none. Shared by the readers of compare/metrics.json.
#include <nlohmann/json.hpp>

#include <initializer_list>

namespace cvd {

// The value at `path` (object keys, outermost first), or null where any part
// is absent or not an object.
inline nlohmann::json at_or_null(const nlohmann::json& j, std::initializer_list<const char*> path) {
  const nlohmann::json* at = &j;
  for (const char* key : path) {
    if (!at->is_object() || !at->contains(key)) return nullptr;
    at = &(*at)[key];
  }
  return *at;
}

}  // namespace cvd
