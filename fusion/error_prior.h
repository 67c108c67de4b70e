// What the estimator has learnt about the rig, carried into a later run (the daemon's
// persisted state) as the error filter's prior: the 27 states of MODEL.md §5 with their
// covariance (the table-angle entries are ignored: the encoders give them afresh), the
// posterior of the bias drift intensity theta (MODEL.md §7) and the accelerometer biases
// of the alignment (MODEL.md §8).
#pragma once

#include "fusion/frames.h"
#include "fusion/state_layout.h"

namespace twinspin {

struct ErrorPrior {
  StateVec x = StateVec::Zero();  // SI, MODEL.md §5 order
  StateMat P = StateMat::Zero();
  double theta = 0.0;                // rad/s^2/sqrt(Hz)
  double sigma_theta = 0.0;          // 0: no information about theta (a uniform prior on the grid)
  Vec3 accel_bias_a = Vec3::Zero();  // m/s^2, sensor axes
  Vec3 accel_bias_b = Vec3::Zero();
};

/// The prior after age_s seconds without data: the gyro biases are Wiener processes of
/// intensity theta (MODEL.md §4, eq. (8)), so their variance grows by theta^2 age; the
/// other states are constant. theta is the larger of the prior's theta and theta_floor
/// (rad/s^2/sqrt(Hz)), so a prior that knows nothing of theta still ages.
[[nodiscard]] ErrorPrior aged(const ErrorPrior& prior, double age_s, double theta_floor);

/// Whether x and P are finite and P is symmetric with a non-negative diagonal (a prior
/// from a file must pass before a filter starts from it); `why` says what is wrong.
[[nodiscard]] bool usable(const ErrorPrior& prior, const char** why);

}  // namespace twinspin
