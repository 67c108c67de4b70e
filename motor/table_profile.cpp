#include "motor/table_profile.h"

#include <algorithm>
#include <cmath>

namespace twinspin::motor {

TableProfile::TableProfile(ModulationLaw law, ProfileLimits limits) : law_(law), lim_(limits) {}

void TableProfile::reset(double t, double angle, double rate) {
  t0_ = t;
  t_ = t;
  ref_ = {angle, std::clamp(rate, -lim_.max_rate_rad_s, lim_.max_rate_rad_s), 0.0};
  matching_rate_ = false;
}

void TableProfile::change_law(double t, double angle, double rate) {
  reset(t, angle, rate);
  matching_rate_ = true;
}

Reference TableProfile::update(double t) {
  const double dt = t - t_;
  if (dt <= 0.0) return ref_;
  const double tau = t - t0_;
  if (matching_rate_) {
    // A change of law: the law's rate at the acceleration limit, no pull onto its angle;
    // once reached, the law continues from the angle the reference has.
    if (advance(std::clamp(law_.rate_at(tau), -lim_.max_rate_rad_s, lim_.max_rate_rad_s), dt)) {
      matching_rate_ = false;
      offset_ = ref_.angle - law_.angle(tau);
    }
  } else {
    // Rate wanted: the law's rate plus a pull onto the law's angle — linear near the law,
    // and never faster than what the acceleration limit can brake within the remaining
    // distance (sqrt(2 a e)), so the approach does not overshoot — within the rate limit.
    // The distance is to where the reference gets at its present rate: on the law it is 0
    // (against the angle before the step the pull would add gain * rate * dt).
    const double e = offset_ + law_.angle(tau) - (ref_.angle + ref_.rate * dt);
    const double pull =
        std::min(lim_.gain_per_s * std::abs(e), std::sqrt(2.0 * 0.5 * lim_.max_accel_rad_s2 * std::abs(e)));
    advance(std::clamp(law_.rate_at(tau) + std::copysign(pull, e), -lim_.max_rate_rad_s, lim_.max_rate_rad_s), dt);
  }
  t_ = t;
  return ref_;
}

bool TableProfile::advance(double wanted, double dt) {
  const double max_dv = lim_.max_accel_rad_s2 * dt;
  const bool reached = std::abs(wanted - ref_.rate) <= max_dv;
  const double rate = reached ? wanted : ref_.rate + std::copysign(max_dv, wanted - ref_.rate);
  ref_.angle += 0.5 * (ref_.rate + rate) * dt;  // trapezoid: the rate changes linearly over dt
  ref_.accel = (rate - ref_.rate) / dt;
  ref_.rate = rate;
  return reached;
}

}  // namespace twinspin::motor
