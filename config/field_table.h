// One table of fields per options struct: each configuration key is written once, with
// how it is read (checked, converted to SI) and how its resolved value is printed with its
// unit. walk_fields() parses a YAML mapping with the table (every error names file, line
// and full key, as yaml::walk); describe_fields() prints one "key = value unit" line each.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "config/yaml_fields.h"

namespace twinspin::config {

/// A key of an options struct O: `key` relative to the table's mapping ("filter.theta_dps2_rthz").
template <class O>
struct Field {
  std::string key;
  /// Reads the node (full key `k` for messages) into the options.
  std::function<void(const std::string& file, const YAML::Node& n, const std::string& k, O& o)> read;
  /// The resolved value with its unit, as people read it.
  std::function<std::string(const O& o)> show;
  /// Instead of "key = show(o)": whole lines (a key whose value is a section of its own).
  std::function<std::vector<std::string>(const O& o)> lines = {};
  /// Printed only when this says so (a section that does not apply); empty: always.
  std::function<bool(const O& o)> shown = {};
};

/// Checks run after a mapping of the table was read: the mapping's key ("bank") -> check(o,
/// node, full key), for keys that constrain each other.
template <class O>
using AfterSection =
    std::map<std::string,
             std::function<void(const std::string& file, O& o, const YAML::Node& n, const std::string& k)>>;

namespace fields {

/// The value and, when there is one, a space and the unit.
inline std::string with_unit(std::string value, const std::string& unit) {
  return unit.empty() ? value : value + " " + unit;
}

/// A number in [lo, hi] in the file's unit; SI = file value * scale. `get(o)` is the member.
template <class O, class Get>
Field<O> number(std::string key, Get get, double lo, double hi, double scale = 1.0, std::string unit = "",
                const char* format = "{:.4g}") {
  return {std::move(key),
          [=](const std::string& file, const YAML::Node& n, const std::string& k, O& o) {
            get(o) = yaml::number(file, n, k, lo, hi) * scale;
          },
          [=](const O& o) { return with_unit(fmt::format(fmt::runtime(format), get(o) / scale), unit); }};
}

/// A number or [x, y, z] in [lo, hi] in the file's unit; SI = file value * scale.
template <class O, class Get>
Field<O> vec3(std::string key, Get get, double lo, double hi, double scale = 1.0, std::string unit = "") {
  return {std::move(key),
          [=](const std::string& file, const YAML::Node& n, const std::string& k, O& o) {
            get(o) = yaml::vec3(file, n, k, lo, hi) * scale;
          },
          [=](const O& o) {
            const Vec3 v = get(o) / scale;
            return with_unit(fmt::format("[{:.4g}, {:.4g}, {:.4g}]", v.x(), v.y(), v.z()), unit);
          }};
}

/// A whole number in [lo, hi].
template <class O, class Get>
Field<O> integer(std::string key, Get get, std::int64_t lo, std::int64_t hi) {
  return {std::move(key),
          [=](const std::string& file, const YAML::Node& n, const std::string& k, O& o) {
            using T = std::remove_reference_t<decltype(get(o))>;
            get(o) = static_cast<T>(yaml::integer(file, n, k, lo, hi));
          },
          [=](const O& o) { return fmt::format("{}", get(o)); }};
}

/// A string (empty only when allow_empty; then printed as `empty_text`).
template <class O, class Get>
Field<O> text(std::string key, Get get, bool allow_empty = false, std::string empty_text = "") {
  return {std::move(key),
          [=](const std::string& file, const YAML::Node& n, const std::string& k, O& o) {
            get(o) = yaml::text(file, n, k, allow_empty);
          },
          [=](const O& o) {
            const std::string& v = get(o);
            return v.empty() && !empty_text.empty() ? empty_text : v;
          }};
}

/// true or false.
template <class O, class Get>
Field<O> boolean(std::string key, Get get) {
  return {std::move(key),
          [=](const std::string& file, const YAML::Node& n, const std::string& k, O& o) {
            get(o) = yaml::boolean(file, n, k);
          },
          [=](const O& o) { return fmt::format("{}", static_cast<bool>(get(o))); }};
}

/// One of the words of `names` (word, value), each standing for a value.
template <class O, class Get, class V>
Field<O> choice(std::string key, Get get, std::vector<std::pair<std::string, V>> names) {
  auto table = std::make_shared<const std::vector<std::pair<std::string, V>>>(std::move(names));
  return {std::move(key),
          [=](const std::string& file, const YAML::Node& n, const std::string& k, O& o) {
            std::vector<std::string> words;
            for (const auto& [w, v] : *table) words.push_back(w);
            const std::string w = yaml::choice(file, n, k, words);
            for (const auto& [word, v] : *table)
              if (word == w) get(o) = v;
          },
          [=](const O& o) {
            for (const auto& [word, v] : *table)
              if (get(o) == v) return word;
            return std::string("(none)");
          }};
}

/// The field, printed only when shown(o).
template <class O, class Shown>
Field<O> when(Shown shown, Field<O> f) {
  f.shown = std::move(shown);
  return f;
}

}  // namespace fields

namespace detail {

/// The handlers of one mapping level: leaf keys read their field; a key with more parts
/// below it is a mapping walked with the handlers of its own level.
template <class O>
std::map<std::string, yaml::Handler> level_handlers(const std::string& file, const std::vector<const Field<O>*>& fs,
                                                    std::size_t depth, const std::string& path, O& o,
                                                    const AfterSection<O>& after) {
  std::map<std::string, std::vector<const Field<O>*>> groups;
  std::map<std::string, yaml::Handler> handlers;
  for (const Field<O>* f : fs) {
    std::size_t start = 0;
    for (std::size_t d = 0; d < depth; ++d) start = f->key.find('.', start) + 1;
    const std::size_t dot = f->key.find('.', start);
    const std::string part = f->key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (dot == std::string::npos) {
      handlers[part] = [&file, f, &o](const YAML::Node& n, const std::string& k) { f->read(file, n, k, o); };
    } else {
      groups[part].push_back(f);
    }
  }
  for (const auto& group : groups) {
    const std::string& part = group.first;
    const std::vector<const Field<O>*>& members = group.second;  // a plain variable: lambdas may capture it
    const std::string sub = path.empty() ? part : path + "." + part;
    handlers[part] = [&file, members, depth, sub, &o, &after](const YAML::Node& n, const std::string& k) {
      yaml::walk(file, n, k, level_handlers(file, members, depth + 1, sub, o, after));
      if (const auto it = after.find(sub); it != after.end()) it->second(file, o, n, k);
    };
  }
  return handlers;
}

}  // namespace detail

/// Reads `map` (its keys named under `prefix` in messages) into o with the table; an
/// unknown key, a wrong type or a value out of range raises ConfigError.
template <class O>
void walk_fields(const std::string& file, const YAML::Node& map, const std::string& prefix,
                 const std::vector<Field<O>>& table, O& o, const AfterSection<O>& after = {}) {
  std::vector<const Field<O>*> fs;
  fs.reserve(table.size());
  for (const Field<O>& f : table) fs.push_back(&f);
  yaml::walk(file, map, prefix, detail::level_handlers(file, fs, 0, "", o, after));
}

/// Every field's resolved value: "key = value unit", in the table's order.
template <class O>
std::vector<std::string> describe_fields(const std::vector<Field<O>>& table, const O& o) {
  std::vector<std::string> out;
  out.reserve(table.size());
  for (const Field<O>& f : table) {
    if (f.shown && !f.shown(o)) continue;
    if (f.lines) {
      for (std::string& line : f.lines(o)) out.push_back(std::move(line));
    } else {
      out.push_back(f.key + " = " + f.show(o));
    }
  }
  return out;
}

}  // namespace twinspin::config
