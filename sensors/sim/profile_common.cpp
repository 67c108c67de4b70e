#include <cmath>
#include <numbers>

#include "sensors/sim/profiles.h"

namespace twinspin::sim {

RampedSpeed ramped_speed(double t_prime, double speed, double ramp) {
  if (t_prime <= 0.0 || speed == 0.0) return {};
  if (t_prime >= ramp) return {speed, 0.0};
  const double w = std::numbers::pi / (2.0 * ramp);
  return {speed * std::sin(w * t_prime), speed * w * std::cos(w * t_prime)};
}

void velocity_along_heading(const RampedSpeed& s, double psi, double psi_dot, Vec3& v_n, Vec3& v_n_dot) {
  const double sp = std::sin(psi), cp = std::cos(psi);
  v_n = Vec3(s.speed * sp, s.speed * cp, 0.0);
  v_n_dot = Vec3(s.speed_dot * sp + s.speed * psi_dot * cp, s.speed_dot * cp - s.speed * psi_dot * sp, 0.0);
}

std::vector<double> start_breakpoints(const ProfileOptions& o, double t_end) {
  std::vector<double> b;
  const double t0 = o.still_duration;
  if (t0 > 0.0 && t0 <= t_end) b.push_back(t0);
  if (o.moving_speed != 0.0 && t0 + o.speed_ramp_time <= t_end) b.push_back(t0 + o.speed_ramp_time);
  return b;
}

}  // namespace twinspin::sim
