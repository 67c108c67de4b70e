// *.gnss.csv (DATA-FORMATS.md): GNSS fixes on the samples' time base.
//
// Columns: t (s), lat, lon (rad), h (m), v_e, v_n, v_u (m/s) — required; sigma_v (m/s),
// sigma_p (m) — optional (NaN when absent or "nan").
#pragma once

#include <optional>
#include <string>

#include "fusion/gnss_fix.h"
#include "sensors/csv/csv_table.h"

namespace twinspin::csv {

class GnssReader {
 public:
  explicit GnssReader(const std::string& path);
  /// Next fix; false at end of file. CsvError on bad rows (file, line, column).
  bool next(GnssFix& fix);
  const std::string& path() const noexcept { return reader_.path(); }

 private:
  CsvReader reader_;
  Row row_;
  std::size_t t_ = 0, lat_ = 0, lon_ = 0, h_ = 0, v_[3]{};
  std::optional<std::size_t> sigma_v_, sigma_p_;
};

class GnssWriter {
 public:
  explicit GnssWriter(const std::string& path);
  /// One fix, full precision. CsvError when t does not strictly increase.
  void write(const GnssFix& fix);
  void close() { writer_.close(); }

 private:
  CsvWriter writer_;
};

}  // namespace twinspin::csv
