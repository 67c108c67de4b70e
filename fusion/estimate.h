// What the estimator says at one time stamp (DATA-FORMATS.md, *.estimates.csv).
#pragma once

#include <array>
#include <cstddef>
#include <string_view>

#include "fusion/frames.h"
#include "fusion/state_layout.h"

namespace twinspin {

enum class Mode { kAlignment, kAutonomous, kGnssAided };

/// "alignment", "autonomous", "gnss_aided".
std::string_view mode_name(Mode m);

/// The grid bank's state (MODEL.md §7): a single filter (no bank), weights settling,
/// weights concentrated, or a reset this step after every filter's likelihood collapsed.
enum class BankStatus { kSingle, kConverging, kLocked, kReset };

/// "single", "converging", "locked", "reset".
std::string_view bank_status_name(BankStatus s);

/// Largest grid bank (fixed-size arrays in the estimate and on the bus).
inline constexpr std::size_t kMaxBankSize = 32;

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
  /// Grid bank: number of filters (1 = single EKF), their theta and normalised weights
  /// (entries past bank_size are 0), and the bank's status.
  std::size_t bank_size = 1;
  std::array<double, kMaxBankSize> bank_theta{};
  std::array<double, kMaxBankSize> bank_weights{};
  BankStatus bank_status = BankStatus::kSingle;
};

/// The attitude at one sample before its filter step (TwinEstimator::integrate, "Publish
/// first" in twin_estimator.h).
struct AttitudeEstimate {
  double t = 0.0;  // s
  Mode mode = Mode::kAlignment;
  Quat q_b_n = Quat::Identity();
  Euler euler;                     // rad
  Euler sigma_euler;               // rad, 1-sigma (the psi covariance before the step)
  Vec3 omega_nb_b = Vec3::Zero();  // rad/s, body axes (TwinEstimator::omega_nb_b())
  Vec3 omega_ib_b = Vec3::Zero();  // rad/s, the corrected body rate (TwinEstimator::omega_ib_b())
  Vec3 f_ib_b = Vec3::Zero();      // m/s^2, body axes (TwinEstimator::f_ib_b())
};

}  // namespace twinspin
