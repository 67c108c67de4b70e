#include "sensors/csv/samples_csv.h"

#include <cmath>
#include <string_view>
#include <utility>

namespace twinspin::csv {

namespace {

constexpr const char* kAxes[3] = {"x", "y", "z"};

std::vector<std::string> samples_columns() {
  std::vector<std::string> c{"t"};
  for (const char* group : {"gyro_a", "acc_a", "gyro_b", "acc_b"})
    for (const char* axis : kAxes) c.push_back(std::string(group) + "_" + axis);
  for (const char* name : {"enc_a", "enc_b", "temp_a", "temp_b", "valid_a", "valid_b"}) c.emplace_back(name);
  return c;
}

bool read_flag(const CsvReader& reader, const Row& row, std::size_t col) {
  const double v = reader.number(row, col);
  if (v == 0.0) return false;
  if (v == 1.0) return true;
  reader.fail(row, col, "must be 0 or 1: \"" + std::string(row.field(col)) + "\"");
}

}  // namespace

SamplesReader::SamplesReader(const std::string& path) : reader_(path, "t"), t_(reader_.require("t")) {
  for (auto [group, index] : {std::pair<const char*, std::size_t*>{"gyro_a_", gyro_a_},
                              {"acc_a_", acc_a_},
                              {"gyro_b_", gyro_b_},
                              {"acc_b_", acc_b_}})
    for (std::size_t i = 0; i < 3; ++i) index[i] = reader_.require(std::string(group) + kAxes[i]);
  // Columns are required in file order so that the first missing one is reported: these
  // two cannot move into the member initializers, ahead of the loop above.
  enc_a_ = reader_.require("enc_a");  // NOLINT(cppcoreguidelines-prefer-member-initializer)
  enc_b_ = reader_.require("enc_b");  // NOLINT(cppcoreguidelines-prefer-member-initializer)
  temp_a_ = reader_.find("temp_a");
  temp_b_ = reader_.find("temp_b");
  valid_a_ = reader_.find("valid_a");
  valid_b_ = reader_.find("valid_b");

  for (const auto& c : reader_.comments()) {
    const std::string_view text = c.text;
    const std::size_t colon = text.find(':');
    if (colon == std::string_view::npos || trim(text.substr(0, colon)) != "imu_sampling") continue;
    const std::string_view value = trim(text.substr(colon + 1));
    if (value == "point") {
      point_sampled_ = true;
    } else if (value == "interval") {
      point_sampled_ = false;
    } else {
      reader_.fail(c.line, "", "imu_sampling must be 'point' or 'interval', not \"" + std::string(value) + "\"");
    }
  }
}

bool SamplesReader::next(SyncedSample& s) {
  if (!reader_.next(row_)) return false;
  const Row& r = row_;
  s.t = reader_.number(r, t_);
  for (Eigen::Index i = 0; i < 3; ++i) {
    const auto k = static_cast<std::size_t>(i);
    s.gyro_a[i] = reader_.number(r, gyro_a_[k]);
    s.acc_a[i] = reader_.number(r, acc_a_[k]);
    s.gyro_b[i] = reader_.number(r, gyro_b_[k]);
    s.acc_b[i] = reader_.number(r, acc_b_[k]);
  }
  s.enc_a = reader_.number(r, enc_a_);
  s.enc_b = reader_.number(r, enc_b_);
  s.temp_a = temp_a_ ? reader_.number_or_nan(r, *temp_a_) : std::nan("");
  s.temp_b = temp_b_ ? reader_.number_or_nan(r, *temp_b_) : std::nan("");
  s.valid_a = valid_a_ ? read_flag(reader_, r, *valid_a_) : true;
  s.valid_b = valid_b_ ? read_flag(reader_, r, *valid_b_) : true;

  if (point_sampled_) {
    const SyncedSample raw = s;
    if (have_previous_) {
      s.gyro_a = 0.5 * (previous_raw_.gyro_a + raw.gyro_a);
      s.acc_a = 0.5 * (previous_raw_.acc_a + raw.acc_a);
      s.gyro_b = 0.5 * (previous_raw_.gyro_b + raw.gyro_b);
      s.acc_b = 0.5 * (previous_raw_.acc_b + raw.acc_b);
      s.valid_a = raw.valid_a && previous_raw_.valid_a;
      s.valid_b = raw.valid_b && previous_raw_.valid_b;
    }
    previous_raw_ = raw;
    have_previous_ = true;
  }
  return true;
}

SamplesWriter::SamplesWriter(const std::string& path)
    : writer_(path, samples_columns(),
              {"twinspin synchronised samples (DATA-FORMATS.md); SI units: s, rad/s, m/s^2, rad, degC",
               "imu_sampling: interval"}) {}

void SamplesWriter::write(const SyncedSample& s) {
  writer_.time(s.t);
  for (const Vec3* v : {&s.gyro_a, &s.acc_a, &s.gyro_b, &s.acc_b})
    for (Eigen::Index i = 0; i < 3; ++i) writer_.number((*v)[i]);
  writer_.number(s.enc_a);
  writer_.number(s.enc_b);
  writer_.number(s.temp_a);
  writer_.number(s.temp_b);
  writer_.text(s.valid_a ? "1" : "0");
  writer_.text(s.valid_b ? "1" : "0");
  writer_.end_row();
}

std::vector<SyncedSample> read_all_samples(const std::string& path) {
  SamplesReader reader(path);
  std::vector<SyncedSample> out;
  SyncedSample s;
  while (reader.next(s)) out.push_back(s);
  return out;
}

void write_all_samples(const std::string& path, const std::vector<SyncedSample>& samples) {
  SamplesWriter writer(path);
  for (const auto& s : samples) writer.write(s);
  writer.close();
}

}  // namespace twinspin::csv
