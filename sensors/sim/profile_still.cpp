#include <algorithm>

#include "sensors/sim/profiles.h"

namespace twinspin::sim {

StillProfile::StillProfile(const ProfileOptions& options)
    : initial_(options.initial),
      accel_(options.still_accel),
      accel_start_(options.still_accel_start),
      accel_duration_(options.still_accel_duration) {}

MotionState StillProfile::at(double t) const {
  MotionState m;
  m.euler = initial_;
  if (accel_ != 0.0 && t > accel_start_) {
    // A level push along the heading: speed a (t - t0) during it, then held.
    const double tp = std::min(t - accel_start_, accel_duration_);
    const bool pushing = t - accel_start_ < accel_duration_;
    velocity_along_heading(RampedSpeed{accel_ * tp, pushing ? accel_ : 0.0}, initial_.heading, 0.0, m.v_n, m.v_n_dot);
  }
  return m;
}

std::vector<double> StillProfile::breakpoints(double t_end) const {
  std::vector<double> b;
  if (accel_ == 0.0) return b;
  for (const double t : {accel_start_, accel_start_ + accel_duration_}) {
    if (t > 0.0 && t <= t_end) b.push_back(t);
  }
  return b;
}

}  // namespace twinspin::sim
