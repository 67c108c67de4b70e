// A results table of the accuracy benchmarks: named rows of one value per variant
// (column), printed for people or as JSON objects for programs.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <fmt/format.h>

namespace twinspin::bench {

struct TableRow {
  std::string name;
  std::vector<double> values;  // one per column; not finite = no value ("-", null)
};

/// {"<column>": {"<row>": value, ...}, ...} without the outer braces.
inline std::string table_json(const std::vector<std::string>& columns, const std::vector<TableRow>& rows) {
  std::string out;
  for (std::size_t v = 0; v < columns.size(); ++v) {
    out += fmt::format("{}\"{}\": {{", v != 0 ? ", " : "", columns[v]);
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const double x = rows[i].values[v];
      out += fmt::format("{}\"{}\": {}", i != 0 ? ", " : "", rows[i].name,
                         std::isfinite(x) ? fmt::format("{:.6g}", x) : "null");
    }
    out += "}";
  }
  return out;
}

/// The header line "metric  <column> ..." and one line per row, 4 significant digits.
inline void print_table(const std::vector<std::string>& columns, const std::vector<TableRow>& rows, int name_width,
                        int value_width) {
  std::printf("%-*s", name_width, "metric");
  for (const auto& c : columns) std::printf(" %*s", value_width, c.c_str());
  std::printf("\n");
  for (const auto& r : rows) {
    std::printf("%-*s", name_width, r.name.c_str());
    for (double x : r.values)
      std::printf(" %*s", value_width, std::isfinite(x) ? fmt::format("{:.4g}", x).c_str() : "-");
    std::printf("\n");
  }
}

}  // namespace twinspin::bench
