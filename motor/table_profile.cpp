#include "motor/table_profile.h"

#include <algorithm>
#include <cmath>

namespace twinspin::motor {

TableProfile::TableProfile(ModulationLaw law, ProfileLimits limits) : law_(law), lim_(limits) {}

void TableProfile::reset(double t, double angle, double rate) {
  t0_ = t;
  t_ = t;
  ref_ = {angle, std::clamp(rate, -lim_.max_rate_rad_s, lim_.max_rate_rad_s), 0.0};
}

Reference TableProfile::update(double t) {
  const double dt = t - t_;
  if (dt <= 0.0) return ref_;
  const double tau = t - t0_;
  // Rate wanted: the law's rate plus a pull onto the law's angle — linear near the law,
  // and never faster than what the acceleration limit can brake within the remaining
  // distance (sqrt(2 a e)), so the approach does not overshoot — within the rate limit.
  const double e = offset_ + law_.angle(tau) - ref_.angle;
  const double pull =
      std::min(lim_.gain_per_s * std::abs(e), std::sqrt(2.0 * 0.5 * lim_.max_accel_rad_s2 * std::abs(e)));
  const double wanted =
      std::clamp(law_.rate_at(tau) + std::copysign(pull, e), -lim_.max_rate_rad_s, lim_.max_rate_rad_s);
  const double dv = std::clamp(wanted - ref_.rate, -lim_.max_accel_rad_s2 * dt, lim_.max_accel_rad_s2 * dt);
  const double rate = ref_.rate + dv;
  ref_.angle += 0.5 * (ref_.rate + rate) * dt;
  ref_.accel = dv / dt;
  ref_.rate = rate;
  t_ = t;
  return ref_;
}

}  // namespace twinspin::motor
