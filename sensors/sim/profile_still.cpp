#include "sensors/sim/profiles.h"

namespace twinspin::sim {

StillProfile::StillProfile(const ProfileOptions& options) : initial_(options.initial) {}

MotionState StillProfile::at(double /*t*/) const {
  MotionState m;
  m.euler = initial_;
  return m;
}

std::vector<double> StillProfile::breakpoints(double /*t_end*/) const { return {}; }

}  // namespace twinspin::sim
