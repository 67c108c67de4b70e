// NMEA 0183 logs for gpsd under gpsfake, written from GNSS fixes (the simulator's track):
// each epoch is RMC (position, speed, course, date), GGA (height, satellites), GSA (fix
// mode, satellites used) and GSV (satellites in view). The fixes are dated 2000-01-01:
// far from any wall clock, so the daemon places them at their receive time (gpsd_fix.h).
#pragma once

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "fusion/gnss_fix.h"
#include "fusion/units.h"

namespace twinspin::testing {

/// "$body*CS" with the NMEA checksum (XOR of the body's bytes).
inline std::string nmea_sentence(const std::string& body) {
  unsigned char cs = 0;
  for (const char c : body) cs ^= static_cast<unsigned char>(c);
  return fmt::format("${}*{:02X}", body, cs);
}

/// ddmm.mmmm,N / dddmm.mmmm,E of an angle in rad.
inline std::string nmea_angle(double rad, bool latitude) {
  const double deg = std::abs(rad) / kDeg;
  const int whole = static_cast<int>(deg);
  const double minutes = (deg - whole) * 60.0;
  const char hemi = latitude ? (rad >= 0 ? 'N' : 'S') : (rad >= 0 ? 'E' : 'W');
  return latitude ? fmt::format("{:02d}{:07.4f},{}", whole, minutes, hemi)
                  : fmt::format("{:03d}{:07.4f},{}", whole, minutes, hemi);
}

/// The sentences of one epoch at fix.t seconds after 2000-01-01 00:00:00 UTC.
inline std::vector<std::string> nmea_epoch(const GnssFix& fix) {
  const double t = fix.t;
  const int day_s = static_cast<int>(std::floor(t));
  const double frac = t - day_s;
  const std::string hms =
      fmt::format("{:02d}{:02d}{:05.2f}", (day_s / 3600) % 24, (day_s / 60) % 60, (day_s % 60) + frac);
  const double speed_kn = std::hypot(fix.v_n.x(), fix.v_n.y()) / 0.514444;
  double track_deg = std::atan2(fix.v_n.x(), fix.v_n.y()) / kDeg;
  if (track_deg < 0) track_deg += 360.0;
  const std::string lat = nmea_angle(fix.lat, true), lon = nmea_angle(fix.lon, false);
  return {
      nmea_sentence(fmt::format("GPRMC,{},A,{},{},{:.3f},{:.1f},010100,,,A", hms, lat, lon, speed_kn, track_deg)),
      nmea_sentence(fmt::format("GPGGA,{},{},{},1,08,0.9,{:.1f},M,0.0,M,,", hms, lat, lon, fix.h)),
      nmea_sentence("GPGSA,A,3,01,02,03,04,05,06,07,08,,,,,1.5,0.9,1.2"),
      nmea_sentence("GPGSV,2,1,08,01,40,083,45,02,17,308,44,03,07,344,40,04,22,228,45"),
      nmea_sentence("GPGSV,2,2,08,05,40,083,45,06,17,308,44,07,07,344,40,08,22,228,45"),
  };
}

/// Writes `lines` to `path` (CRLF line ends, as receivers send them).
inline void write_nmea_log(const std::string& path, const std::vector<std::string>& lines) {
  std::ofstream out(path, std::ios::binary);
  for (const std::string& s : lines) out << s << "\r\n";
}

}  // namespace twinspin::testing
