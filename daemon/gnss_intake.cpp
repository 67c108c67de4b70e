#include "daemon/gnss_intake.h"

#include <cmath>
#include <limits>

namespace twinspin::daemon {

std::string_view verdict_text(GnssVerdict v) {
  switch (v) {
    case GnssVerdict::kOk: return "ok";
    case GnssVerdict::kInvalid: return "invalid";
    case GnssVerdict::kFuture: return "stamped in the future";
    case GnssVerdict::kStale: return "too old";
    case GnssVerdict::kSpeed: return "implausible velocity";
  }
  return "?";
}

GnssVerdict check_fix(const GnssFix& fix, const GnssLimits& limits) {
  const bool finite = std::isfinite(fix.lat) && std::isfinite(fix.lon) && std::isfinite(fix.h) && fix.v_n.allFinite();
  const bool sigmas = std::isfinite(fix.sigma_v) && fix.sigma_v > 0.0 && fix.sigma_v <= kMaxGnssSigmaV &&
                      (std::isnan(fix.sigma_p) || (std::isfinite(fix.sigma_p) && fix.sigma_p >= 0.0));
  if (!finite || !sigmas) return GnssVerdict::kInvalid;
  if (!(fix.v_n.norm() <= limits.max_speed_mps)) return GnssVerdict::kSpeed;
  return GnssVerdict::kOk;
}

GnssVerdict check_stamp(std::int64_t stamp_ns, std::int64_t now_ns, const GnssLimits& limits) {
  // In double seconds: no overflow whatever the stamps are.
  const double ahead_s = (static_cast<double>(stamp_ns) - static_cast<double>(now_ns)) * 1e-9;
  if (ahead_s > limits.max_future_s) return GnssVerdict::kFuture;
  if (-ahead_s > limits.max_age_s) return GnssVerdict::kStale;
  return GnssVerdict::kOk;
}

GnssFix from_bus(const twinspin_bus_GnssFix& f) {
  GnssFix fix;
  fix.t = std::numeric_limits<double>::quiet_NaN();
  fix.lat = f.latitude_rad;
  fix.lon = f.longitude_rad;
  fix.h = f.height_m;
  fix.v_n = Vec3(f.velocity_enu[0], f.velocity_enu[1], f.velocity_enu[2]);
  fix.sigma_p = f.sigma_position_m;
  fix.sigma_v = f.sigma_velocity_mps;
  return fix;
}

}  // namespace twinspin::daemon
