// Test configurations built from structured edits of a shipped YAML file: each edit sets
// the value at a key path ("sim.time_scale", "estimator.alignment.finish") to a YAML value
// ("5", "off", "[{imu: a, from_s: 15, duration_s: 10}]"), making the mappings on the way
// when they are missing; the document is emitted again (its comments are dropped).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace twinspin::testing {

/// (key path, YAML value) pairs, applied in order.
using YamlEdits = std::vector<std::pair<std::string, std::string>>;

/// root's node at `path` set to `value` (YAML text; "" is the empty string).
inline void set_key(const YAML::Node& root, const std::string& path, const std::string& value) {
  YAML::Node node = root;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = path.find('.', start);
    const std::string part = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (dot == std::string::npos) {
      node[part] = value.empty() ? YAML::Node(std::string()) : YAML::Load(value);
      return;
    }
    if (!node[part].IsMap()) node[part] = YAML::Node(YAML::NodeType::Map);
    YAML::Node next = node[part];
    node.reset(next);
    start = dot + 1;
  }
}

/// The YAML text `text` with the edits applied.
inline std::string edited_yaml(const std::string& text, const YamlEdits& edits) {
  YAML::Node root = YAML::Load(text);
  for (const auto& [path, value] : edits) set_key(root, path, value);
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

}  // namespace twinspin::testing
