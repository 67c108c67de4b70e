// *.truth.csv (DATA-FORMATS.md): what a simulation knows, one row per sample time.
//
// Columns: t, heading, pitch, roll (rad), q_w, q_x, q_y, q_z (true q_b_n), phi_a, phi_b
// (rad), bias_a_x..z, bias_b_x..z (rad/s) — required; v_e, v_n, v_u (m/s) — optional as
// a set (all three or none). A row whose three velocity fields are all "nan" has no
// velocity (TruthRow::v_n empty); a partly nan velocity is an error.
#pragma once

#include <string>
#include <vector>

#include "sensors/csv/csv_table.h"
#include "sensors/truth_types.h"

namespace twinspin::csv {

class TruthReader {
 public:
  explicit TruthReader(const std::string& path);
  /// Next row; false at end of file. CsvError on bad rows.
  bool next(TruthRow& row);
  /// True when the file has the velocity columns.
  bool has_velocity() const noexcept { return v_[0].has_value(); }
  const std::string& path() const noexcept { return reader_.path(); }

 private:
  CsvReader reader_;
  Row row_;
  std::size_t t_ = 0, euler_[3]{}, q_[4]{}, phi_a_ = 0, phi_b_ = 0, bias_a_[3]{}, bias_b_[3]{};
  std::optional<std::size_t> v_[3];
};

class TruthWriter {
 public:
  /// with_velocity: write the v_e, v_n, v_u columns (rows without v_n get "nan" there;
  /// without the columns a row's v_n is not written).
  explicit TruthWriter(const std::string& path, bool with_velocity = true);
  /// One row, full precision. CsvError when t does not strictly increase.
  void write(const TruthRow& row);
  void close() { writer_.close(); }

 private:
  CsvWriter writer_;
  bool with_velocity_;
};

std::vector<TruthRow> read_all_truth(const std::string& path);
void write_all_truth(const std::string& path, const std::vector<TruthRow>& rows, bool with_velocity = true);

}  // namespace twinspin::csv
