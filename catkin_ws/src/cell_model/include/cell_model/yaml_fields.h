// Strict reading of configuration YAML: unknown keys and wrong types are errors naming the key's
// path ("tracking.gate_m: wrong type"), so that a typo in a config refuses to start instead of
// silently keeping a default. Header-only; users link yaml-cpp.
#pragma once

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <initializer_list>
#include <stdexcept>
#include <string>

namespace cell_model
{

/// `path.key` (or `key` at the root).
inline std::string yamlKeyPath(const std::string& path, const std::string& key)
{
  return path.empty() ? key : path + "." + key;
}

/// Throws std::invalid_argument unless `node` is a map whose keys are all in `keys`.
inline void yamlAllowOnly(const YAML::Node& node, const std::string& path, std::initializer_list<const char*> keys)
{
  if (!node.IsMap())
    throw std::invalid_argument((path.empty() ? std::string("the document") : path) + ": must be a map");
  for (const auto& kv : node)
  {
    const std::string key = kv.first.as<std::string>();
    if (std::none_of(keys.begin(), keys.end(), [&](const char* k) { return key == k; }))
      throw std::invalid_argument(yamlKeyPath(path, key) + ": unknown key");
  }
}

/// Reads node[key] into value when present (value keeps its default otherwise); throws
/// std::invalid_argument naming the key on a wrong type.
template <typename T>
void yamlRead(const YAML::Node& node, const char* key, const std::string& path, T& value)
{
  if (!node[key])
    return;
  try
  {
    value = node[key].as<T>();
  }
  catch (const YAML::Exception&)
  {
    throw std::invalid_argument(yamlKeyPath(path, key) + ": wrong type");
  }
}

}  // namespace cell_model
