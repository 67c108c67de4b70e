#include "config/yaml_fields.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <system_error>

#include <fmt/format.h>

#include "fusion/units.h"

namespace twinspin::config::yaml {

std::vector<EncoderHarmonic> harmonic_table(const std::string& file, const YAML::Node& n, const std::string& key) {
  if (!n.IsSequence()) fail(file, n, key, "expected a list of [k, a_deg, b_deg]");
  std::vector<EncoderHarmonic> hs;
  for (const auto& h : n) {
    if (!h.IsSequence() || h.size() != 3) fail(file, h, key, "expected [k, a_deg, b_deg]");
    hs.push_back(EncoderHarmonic{static_cast<int>(integer(file, h[0], key, 1, 64)),
                                 number(file, h[1], key, -10.0, 10.0) * kDeg,
                                 number(file, h[2], key, -10.0, 10.0) * kDeg});
  }
  if (hs.size() > kMaxEncoderHarmonics) fail(file, n, key, fmt::format("at most {} harmonics", kMaxEncoderHarmonics));
  return hs;
}

std::string harmonics_text(const std::vector<EncoderHarmonic>& hs) {
  std::string out = "[";
  for (const EncoderHarmonic& h : hs)
    out += fmt::format("{}[{}, {:.5g}, {:.5g}]", out.size() > 1 ? ", " : "", h.k, h.a / kDeg, h.b / kDeg);
  return out + "]";
}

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

std::int64_t integer(const std::string& file, const YAML::Node& n, const std::string& key, std::int64_t lo,
                     std::int64_t hi) {
  if (!n.IsScalar()) fail(file, n, key, "expected a whole number");
  const std::string& s = n.Scalar();
  std::size_t used = 0;
  long long v = 0;
  try {
    v = std::stoll(s, &used, 0);  // base 0: decimal, 0x hexadecimal
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != s.size() || (s.size() > 1 && s[0] == '0' && s[1] != 'x' && s[1] != 'X'))
    fail(file, n, key, fmt::format("not a whole number: '{}'", s));
  if (v < lo || v > hi) fail(file, n, key, fmt::format("{} is out of range [{}, {}]", s, lo, hi));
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

std::string text(const std::string& file, const YAML::Node& n, const std::string& key, bool allow_empty) {
  if (!n.IsScalar() || (!allow_empty && n.Scalar().empty()))
    fail(file, n, key, allow_empty ? "expected a string" : "expected a non-empty string");
  return n.Scalar();
}

std::vector<std::string> words(const std::string& file, const YAML::Node& n, const std::string& key, std::size_t size) {
  if (!n.IsSequence() || n.size() == 0 || (size != 0 && n.size() != size))
    fail(file, n, key, size != 0 ? fmt::format("expected a list of {} items", size) : "expected a non-empty list");
  std::vector<std::string> out;
  for (const auto& item : n) out.push_back(text(file, item, key));
  return out;
}

void walk(const std::string& file, const YAML::Node& map, const std::string& prefix,
          const std::map<std::string, Handler>& handlers) {
  if (!map.IsMap()) fail(file, map, prefix.empty() ? "(top level)" : prefix, "expected a mapping");
  for (const auto& kv : map) {
    if (!kv.first.IsScalar() || kv.first.Scalar().empty())
      fail(file, kv.first, prefix.empty() ? "(top level)" : prefix,
           "a key must be a word, not a list, a mapping or null");
    const std::string& key = kv.first.Scalar();
    std::string full = prefix;  // "prefix.key", or "key" at the top level
    if (!full.empty()) full += '.';
    full += key;
    const auto it = handlers.find(key);
    if (it == handlers.end()) fail(file, kv.first, full, "unknown key");
    it->second(kv.second, full);
  }
}

YAML::Node parse(const std::string& yaml_text, const std::string& file) {
  try {
    return YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(fmt::format("{}:{}: {}", file, e.mark.line + 1, e.msg));
  }
}

std::string read_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw ConfigError(fmt::format("{}: is a directory, not a configuration file", path));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(fmt::format("{}: cannot open the configuration file", path));
  std::string text(kMaxFileBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw ConfigError(fmt::format("{}: read error", path));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxFileBytes)
    throw ConfigError(fmt::format("{}: larger than {} bytes: not a configuration file", path, kMaxFileBytes));
  return text;
}

}  // namespace twinspin::config::yaml
