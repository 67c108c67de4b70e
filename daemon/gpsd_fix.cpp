#include "daemon/gpsd_fix.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "fusion/units.h"

namespace twinspin::daemon {

namespace {

/// gpsd's error estimates are 95 % bounds: about 2 sigma.
constexpr double kSigmaPer95 = 0.5;

bool finite(double v) { return std::isfinite(v); }

}  // namespace

std::string_view outcome_text(GpsdOutcome o) {
  switch (o) {
    case GpsdOutcome::kFix: return "fix";
    case GpsdOutcome::kRepeat: return "epoch already taken";
    case GpsdOutcome::kNoFix: return "no fix";
    case GpsdOutcome::kNoTime: return "no fix time";
    case GpsdOutcome::kNoPosition: return "no position";
    case GpsdOutcome::kNoVelocity: return "no velocity";
  }
  return "?";
}

std::int64_t gpsd_stamp_ns(double report_unix_s, std::int64_t receive_mono_ns, double receive_unix_s,
                           const GpsdOptions& o, bool& receive_time) {
  const double age_s = receive_unix_s - report_unix_s;  // NaN without a report time
  receive_time = !(std::abs(age_s - o.latency_s) <= o.max_clock_offset_s);
  const double back_s = receive_time ? o.latency_s : age_s;
  return receive_mono_ns - std::llround(back_s * 1e9);
}

GpsdConversion GpsdFixMaker::take(const GpsdReport& r, std::int64_t receive_mono_ns, double receive_unix_s) {
  GpsdConversion c;
  if (r.mode < 2) {
    c.outcome = GpsdOutcome::kNoFix;
    return c;
  }
  if (!finite(r.time_unix_s)) {
    c.outcome = GpsdOutcome::kNoTime;
    return c;
  }
  if (!finite(r.lat_deg) || !finite(r.lon_deg)) {
    c.outcome = GpsdOutcome::kNoPosition;
    return c;
  }
  // gpsd reports every sentence of an epoch (RMC, GGA, GSA, ...): the first with a
  // velocity is the epoch's fix.
  if (last_epoch_ && *last_epoch_ == r.time_unix_s) {
    c.outcome = GpsdOutcome::kRepeat;
    return c;
  }
  double sigma_v = finite(r.eps_mps) && r.eps_mps > 0.0 ? kSigmaPer95 * r.eps_mps : options_.sigma_velocity_mps;
  twinspin_bus_GnssFix& f = c.fix;
  const double up = finite(r.vel_d_mps) ? -r.vel_d_mps : finite(r.climb_mps) ? r.climb_mps : 0.0;
  if (finite(r.vel_n_mps) && finite(r.vel_e_mps)) {
    f.velocity_enu[0] = r.vel_e_mps;
    f.velocity_enu[1] = r.vel_n_mps;
  } else if (finite(r.speed_mps) && finite(r.track_deg)) {
    f.velocity_enu[0] = r.speed_mps * std::sin(r.track_deg * kDeg);
    f.velocity_enu[1] = r.speed_mps * std::cos(r.track_deg * kDeg);
  } else if (finite(r.speed_mps)) {
    // A speed without a course (a receiver standing still often gives none): the
    // direction is unknown, each component is within the speed of zero.
    sigma_v = std::hypot(sigma_v, r.speed_mps);
  } else {
    c.outcome = GpsdOutcome::kNoVelocity;
    return c;
  }
  f.velocity_enu[2] = up;
  f.latitude_rad = r.lat_deg * kDeg;
  f.longitude_rad = r.lon_deg * kDeg;
  f.height_m = finite(r.height_m) ? r.height_m : 0.0;  // a 2D fix: the aiding uses the velocity
  f.sigma_velocity_mps = sigma_v;
  f.sigma_position_m = finite(r.epx_m) && finite(r.epy_m) ? kSigmaPer95 * std::max(r.epx_m, r.epy_m)
                                                          : std::numeric_limits<double>::quiet_NaN();
  f.stamp_ns = gpsd_stamp_ns(r.time_unix_s, receive_mono_ns, receive_unix_s, options_, c.receive_time);
  last_epoch_ = r.time_unix_s;
  c.outcome = GpsdOutcome::kFix;
  return c;
}

}  // namespace twinspin::daemon
