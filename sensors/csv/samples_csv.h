// *.samples.csv (DATA-FORMATS.md): synchronised samples of the rig.
//
// Columns: t, gyro_a_x..z, acc_a_x..z, gyro_b_x..z, acc_b_x..z, enc_a, enc_b (required);
// temp_a, temp_b (optional, NaN when absent; "nan" allowed in the field);
// valid_a, valid_b (optional, 0 or 1, default 1). Units SI: s, rad/s, m/s², rad, °C.
//
// Sampling convention. Gyro and accelerometer values are means over (t_{k-1}, t_k],
// encoder angles point samples at t_k. A file containing the comment line
// `# imu_sampling: point` holds point samples of gyro and accelerometer instead;
// SamplesReader then converts them to interval means with the trapezoid rule,
//     mean over (t_{k-1}, t_k] ≈ (x_{k-1} + x_k) / 2,
// leaves the first row as it is (there is no earlier sample) and marks a row's IMU
// invalid when that IMU's sample k or k-1 is invalid (the mean needs both). Encoders,
// temperatures and t are not changed. `# imu_sampling: interval` states the default
// explicitly; any other value is an error. SamplesWriter always writes interval means.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "fusion/synced_sample.h"
#include "sensors/csv/csv_table.h"

namespace twinspin::csv {

class SamplesReader {
 public:
  /// Opens the file and reads its header; CsvError on a bad header.
  explicit SamplesReader(const std::string& path);

  /// Next sample (interval-mean convention); false at end of file. CsvError on bad rows.
  bool next(SyncedSample& sample);
  /// True when the file said `# imu_sampling: point` (and the reader converts).
  bool point_sampled() const noexcept { return point_sampled_; }
  const std::string& path() const noexcept { return reader_.path(); }

 private:
  CsvReader reader_;
  Row row_;
  std::size_t t_ = 0, gyro_a_[3]{}, acc_a_[3]{}, gyro_b_[3]{}, acc_b_[3]{}, enc_a_ = 0, enc_b_ = 0;
  std::optional<std::size_t> temp_a_, temp_b_, valid_a_, valid_b_;
  bool point_sampled_ = false;
  bool have_previous_ = false;
  SyncedSample previous_raw_;  // point-sampled mode: the previous row as read
};

class SamplesWriter {
 public:
  /// Writes the header (all columns, temp and valid included). CsvError if it cannot open.
  explicit SamplesWriter(const std::string& path);
  /// One row, full precision (reads back bit-exactly; NaN temperatures as "nan").
  /// CsvError when t does not strictly increase.
  void write(const SyncedSample& sample);
  /// Flush and close; CsvError on a write error (the destructor closes silently).
  void close() { writer_.close(); }

 private:
  CsvWriter writer_;
};

/// Reads a whole samples file.
std::vector<SyncedSample> read_all_samples(const std::string& path);
/// Writes a whole samples file.
void write_all_samples(const std::string& path, const std::vector<SyncedSample>& samples);

}  // namespace twinspin::csv
