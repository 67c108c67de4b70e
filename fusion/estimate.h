// What the estimator says at one time stamp (DATA-FORMATS.md, *.estimates.csv).
#pragma once

#include <string_view>

#include "fusion/frames.h"
#include "fusion/state_layout.h"

namespace twinspin {

enum class Mode { kAlignment, kAutonomous, kGnssAided };

/// "alignment", "autonomous", "gnss_aided".
std::string_view mode_name(Mode m);

struct Estimate {
  double t = 0.0;  // s
  Quat q_b_n = Quat::Identity();
  Euler euler;                    // rad
  Euler sigma_euler;              // rad, 1-sigma of the angles (0 where not modelled)
  StateVec x = StateVec::Zero();  // MODEL.md §5 states, SI
  StateVec sigma = StateVec::Zero();
  double theta = 0.0;  // rad/s^2/sqrt(Hz): the filter's (or bank's) theta
  double sigma_theta = 0.0;
  Mode mode = Mode::kAutonomous;
};

}  // namespace twinspin
