// Constant-rate heading turns, alternating in sign, after the still period.
#include <algorithm>
#include <cmath>

#include "sensors/sim/profiles.h"

namespace twinspin::sim {

TurnsProfile::TurnsProfile(const ProfileOptions& options) : o_(options) {}

MotionState TurnsProfile::at(double t) const {
  MotionState m;
  m.euler = o_.initial;
  const double tp = t - o_.still_duration;
  if (tp <= 0.0) return m;

  // Segment n: turn for turn_duration (sign + for even n, - for odd), then pause. The
  // heading at the start of an even segment is the initial one, of an odd one + rate T.
  const double segment = o_.turn_duration + o_.turn_pause;
  const double n = std::floor(tp / segment);
  const double within = tp - n * segment;
  const bool odd = std::fmod(n, 2.0) != 0.0;
  const double sign = odd ? -1.0 : 1.0;
  const double swing = o_.turn_rate * o_.turn_duration;
  const bool turning = within < o_.turn_duration;
  m.euler.heading += (odd ? swing : 0.0) + sign * o_.turn_rate * (turning ? within : o_.turn_duration);
  m.euler_rate.heading = turning ? sign * o_.turn_rate : 0.0;

  velocity_along_heading(ramped_speed(tp, o_.moving_speed, o_.speed_ramp_time), m.euler.heading, m.euler_rate.heading,
                         m.v_n, m.v_n_dot);
  return m;
}

std::vector<double> TurnsProfile::breakpoints(double t_end) const {
  std::vector<double> b = start_breakpoints(o_, t_end);
  const double t0 = o_.still_duration;
  const double segment = o_.turn_duration + o_.turn_pause;
  for (double n = 0.0;; n += 1.0) {
    const double start = t0 + n * segment;
    if (start > t_end) break;
    if (n > 0.0) b.push_back(start);
    if (o_.turn_pause > 0.0 && start + o_.turn_duration <= t_end) b.push_back(start + o_.turn_duration);
  }
  std::sort(b.begin(), b.end());
  b.erase(std::unique(b.begin(), b.end()), b.end());
  return b;
}

}  // namespace twinspin::sim
