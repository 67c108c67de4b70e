// The table the accuracy benchmarks print: named columns (variants), rows of one metric
// each; as text or as a JSON object {"title": {"column": {"row": value}}}.
#pragma once

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

namespace twinspin::bench {

struct Table {
  std::vector<std::string> columns;
  std::vector<std::pair<std::string, std::vector<double>>> rows;

  /// A row: f(results of one column) for every column (res[column][seed]).
  template <class Result, class F>
  void add(const std::string& name, const std::vector<std::vector<Result>>& res, F&& f) {
    std::vector<double> v;
    v.reserve(res.size());
    for (const auto& r : res) v.push_back(f(r));
    rows.emplace_back(name, v);
  }

  /// Prints the table under `title`, or appends it to json_out ("title": {...}).
  void print(bool json, const std::string& title, std::string& json_out) const {
    if (json) {
      json_out += fmt::format("{}\"{}\": {{", json_out.empty() ? "" : ", ", title);
      for (std::size_t c = 0; c < columns.size(); ++c) {
        json_out += fmt::format("{}\"{}\": {{", c ? ", " : "", columns[c]);
        for (std::size_t i = 0; i < rows.size(); ++i) {
          const double x = rows[i].second[c];
          json_out += fmt::format("{}\"{}\": {}", i ? ", " : "", rows[i].first,
                                  std::isfinite(x) ? fmt::format("{:.6g}", x) : "null");
        }
        json_out += "}";
      }
      json_out += "}";
      return;
    }
    std::printf("\n%s\n%-34s", title.c_str(), "metric");
    for (const auto& c : columns) std::printf(" %12s", c.c_str());
    std::printf("\n");
    for (const auto& [name, values] : rows) {
      std::printf("%-34s", name.c_str());
      for (double x : values) std::printf(" %12s", std::isfinite(x) ? fmt::format("{:.4g}", x).c_str() : "-");
      std::printf("\n");
    }
  }
};

/// A program's only table: as text under `title`, or as the JSON object {"title": {...}}.
inline void print_only_table(const Table& t, bool json, const std::string& title) {
  std::string json_out;
  t.print(json, title, json_out);
  if (json) std::printf("{%s}\n", json_out.c_str());
}

/// RMS over runs of get(run).
template <class Result, class F>
double rms_of(const std::vector<Result>& rs, F&& get) {
  double s = 0.0;
  for (const auto& r : rs) s += get(r) * get(r);
  return std::sqrt(s / static_cast<double>(rs.size()));
}

}  // namespace twinspin::bench
