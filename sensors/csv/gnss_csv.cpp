#include "sensors/csv/gnss_csv.h"

#include <cmath>
#include <numbers>

namespace twinspin::csv {

namespace {
constexpr const char* kVel[3] = {"v_e", "v_n", "v_u"};
}

GnssReader::GnssReader(const std::string& path)
    : reader_(path, "t"),
      t_(reader_.require("t")),
      lat_(reader_.require("lat")),
      lon_(reader_.require("lon")),
      h_(reader_.require("h")),
      sigma_v_(reader_.find("sigma_v")),
      sigma_p_(reader_.find("sigma_p")) {
  for (std::size_t i = 0; i < 3; ++i) v_[i] = reader_.require(kVel[i]);
}

bool GnssReader::next(GnssFix& fix) {
  if (!reader_.next(row_)) return false;
  fix.t = reader_.number(row_, t_);
  fix.lat = reader_.number(row_, lat_);
  fix.lon = reader_.number(row_, lon_);
  fix.h = reader_.number(row_, h_);
  for (Eigen::Index i = 0; i < 3; ++i) fix.v_n[i] = reader_.number(row_, v_[static_cast<std::size_t>(i)]);
  fix.sigma_v = sigma_v_ ? reader_.number_or_nan(row_, *sigma_v_) : std::nan("");
  fix.sigma_p = sigma_p_ ? reader_.number_or_nan(row_, *sigma_p_) : std::nan("");
  if (std::abs(fix.lat) > 0.5 * std::numbers::pi) reader_.fail(row_.line(), "lat", "latitude beyond +-pi/2 rad");
  return true;
}

GnssWriter::GnssWriter(const std::string& path)
    : writer_(path, {"t", "lat", "lon", "h", "v_e", "v_n", "v_u", "sigma_v", "sigma_p"},
              {"twinspin GNSS fixes (DATA-FORMATS.md); SI units: s, rad, m, m/s; sigma_v per component, sigma_p "
               "horizontal"}) {}

void GnssWriter::write(const GnssFix& fix) {
  writer_.time(fix.t);
  writer_.number(fix.lat);
  writer_.number(fix.lon);
  writer_.number(fix.h);
  for (Eigen::Index i = 0; i < 3; ++i) writer_.number(fix.v_n[i]);
  writer_.number(fix.sigma_v);
  writer_.number(fix.sigma_p);
  writer_.end_row();
}

}  // namespace twinspin::csv
