#include "tools/lib/yaml_keys.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

namespace twinspin::tools::yaml {

void fail(const std::string& file, const YAML::Node& node, const std::string& key, const std::string& why) {
  const int line = node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
  throw ConfigError(fmt::format("{}:{}: key '{}': {}", file, line, key, why));
}

double number(const std::string& file, const YAML::Node& n, const std::string& key, double lo, double hi) {
  if (!n.IsScalar()) fail(file, n, key, "expected a number");
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    fail(file, n, key, fmt::format("not a number: '{}'", n.Scalar()));
  }
  if (!std::isfinite(v) || v < lo || v > hi) fail(file, n, key, fmt::format("{} is out of range [{}, {}]", v, lo, hi));
  return v;
}

long long integer(const std::string& file, const YAML::Node& n, const std::string& key, long long lo, long long hi) {
  if (!n.IsScalar()) fail(file, n, key, "expected an integer");
  long long v = 0;
  try {
    v = n.as<long long>();
  } catch (const YAML::Exception&) {
    fail(file, n, key, fmt::format("not an integer: '{}'", n.Scalar()));
  }
  if (v < lo || v > hi) fail(file, n, key, fmt::format("{} is out of range [{}, {}]", v, lo, hi));
  return v;
}

bool boolean(const std::string& file, const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) fail(file, n, key, "expected true or false");
  try {
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    fail(file, n, key, fmt::format("expected true or false, got '{}'", n.Scalar()));
  }
}

std::string text(const std::string& file, const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) fail(file, n, key, "expected a text");
  return n.Scalar();
}

Vec3 vec3(const std::string& file, const YAML::Node& n, const std::string& key, double lo, double hi) {
  if (n.IsScalar()) return Vec3::Constant(number(file, n, key, lo, hi));
  if (!n.IsSequence() || n.size() != 3) fail(file, n, key, "expected a number or a list of 3 numbers (x, y, z)");
  return Vec3(number(file, n[0], key, lo, hi), number(file, n[1], key, lo, hi), number(file, n[2], key, lo, hi));
}

std::string choice(const std::string& file, const YAML::Node& n, const std::string& key,
                   const std::vector<std::string>& allowed) {
  if (!n.IsScalar()) fail(file, n, key, "expected a word");
  const std::string& v = n.Scalar();
  for (const auto& a : allowed)
    if (a == v) return v;
  std::string list;
  for (const auto& a : allowed) {
    if (!list.empty()) list += ", ";
    list += a;
  }
  fail(file, n, key, fmt::format("'{}' is not one of: {}", v, list));
}

void walk(const std::string& file, const YAML::Node& map, const std::string& prefix,
          const std::map<std::string, Handler>& handlers) {
  if (!map.IsMap()) fail(file, map, prefix.empty() ? "(top level)" : prefix, "expected a mapping");
  for (const auto& kv : map) {
    const auto key = kv.first.as<std::string>();
    std::string full = prefix;  // "prefix.key", or "key" at the top level
    if (!full.empty()) full += '.';
    full += key;
    const auto it = handlers.find(key);
    if (it == handlers.end()) fail(file, kv.first, full, "unknown key");
    it->second(kv.second, full);
  }
}

YAML::Node load_text(const std::string& yaml_text, const std::string& file) {
  try {
    return YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(fmt::format("{}:{}: {}", file, e.mark.line + 1, e.msg));
  }
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(fmt::format("{}: cannot open the configuration file", path));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace twinspin::tools::yaml
