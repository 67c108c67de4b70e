// What the estimator has learnt about the rig, carried into a later run (the daemon's
// persisted state) as the error filter's prior: the states of MODEL.md §5 and §11 with
// their covariance (a prior without the §11 states has a zero block for them: the filter
// keeps its own initial values there, GridBank::start_from) (the table-angle entries are ignored: the encoders give
// them afresh), the posterior of the bias drift intensity theta (MODEL.md §7) and the accelerometer biases of the
// alignment (MODEL.md §8).
#pragma once

#include "fusion/frames.h"
#include "fusion/state_layout.h"
#include "fusion/units.h"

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

/// The largest magnitudes a usable prior's estimates and 1-sigmas may have. A prior from a
/// file beyond them is not the rig's: each is 10-100 times what Table 1 (MODEL.md §4)
/// and the MPU6050's data sheet allow, so none cuts off a real rig.
struct PriorBounds {
  double gyro_bias = 0.7;           // rad/s: 40 deg/s, twice the MPU6050's zero-rate tolerance
  double scale_misalignment = 0.1;  // each element of C_A, C_B: 10 % scale, 5.7 deg (Table 1: 0.002, 1 deg)
  double delta = 0.2;               // rad: 11 deg (Table 1: 1 deg)
  double theta = 1e-3;              // rad/s^2/sqrt(Hz): 100 x Table 1's 6e-4 deg/s^2/sqrt(Hz)
  double accel_bias = 5.0;          // m/s^2: 10 x the raw MPU6050's 0.5 m/s^2
  /// MODEL.md §11: each entry of G_A, G_B, rad/s per m/s^2: 10 deg/s/g, 100 x the
  /// MPU6050's typical 0.1 deg/s/g.
  double g_sensitivity = 10.0 * kDeg / 9.80665;
  double time_offset = 0.1;  // s: tau_b, 50 x a 500 Hz sample interval
};
inline constexpr PriorBounds kPriorBounds{};

/// Whether the prior can start a filter (a prior from a file must pass first): x, P,
/// theta and the accelerometer biases finite; P symmetric and positive semi-definite
/// (its x~ block; the table angles are not used); estimates and 1-sigmas within
/// kPriorBounds. `why` says what is wrong.
[[nodiscard]] bool usable(const ErrorPrior& prior, const char** why);

}  // namespace twinspin
