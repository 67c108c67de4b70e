// *.estimates.csv (DATA-FORMATS.md): what the filter says.
//
// Columns, in the order the writer uses (the reader matches them by name):
//   t (s); heading, pitch, roll (rad); sigma_heading, sigma_pitch, sigma_roll (rad);
//   q_w, q_x, q_y, q_z (q_b_n); the 27 states of twinspin::state::names() (SI); then
//   sigma_<name> for each of them; theta, sigma_theta (rad/s^2/sqrt(Hz)); mode (text:
//   alignment | autonomous | gnss_aided, see mode_name()); then any extra columns.
// All of these are required by the reader. Every numeric field except t may be "nan"
// (a diverged filter says so instead of making its output unreadable).
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "fusion/estimate.h"
#include "sensors/csv/csv_table.h"

namespace twinspin::csv {

/// Column names of the estimates file, without extra columns.
const std::vector<std::string>& estimates_columns();

/// The Mode whose mode_name() is text, if any.
std::optional<Mode> parse_mode(std::string_view text);

class EstimatesWriter {
 public:
  /// extra_columns: names of additional numeric columns after mode (e.g. bank weights).
  explicit EstimatesWriter(const std::string& path, const std::vector<std::string>& extra_columns = {});
  /// One row. extra must have one value per extra column (std::invalid_argument
  /// otherwise). CsvError when t does not strictly increase.
  void write(const Estimate& estimate, std::span<const double> extra = {});
  void close() { writer_.close(); }

 private:
  CsvWriter writer_;
  std::size_t n_extra_;
};

class EstimatesReader {
 public:
  /// extra_columns: additional numeric columns to read (required when listed; "nan" ok).
  explicit EstimatesReader(const std::string& path, const std::vector<std::string>& extra_columns = {});
  /// Next row; false at end of file. CsvError on bad rows or an unknown mode.
  bool next(Estimate& estimate);
  /// The extra columns' values of the row last read by next(), in the constructor's order.
  std::span<const double> extra() const noexcept { return extra_values_; }
  const std::string& path() const noexcept { return reader_.path(); }

 private:
  CsvReader reader_;
  Row row_;
  std::vector<std::size_t> index_;  // estimates_columns() -> file column
  std::vector<std::size_t> extra_index_;
  std::vector<double> extra_values_;
};

std::vector<Estimate> read_all_estimates(const std::string& path);

}  // namespace twinspin::csv
