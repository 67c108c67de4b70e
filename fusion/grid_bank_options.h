// Tunable constants of the adaptive grid bank (MODEL.md §7). SI units inside: theta in
// rad/s^2/sqrt(Hz), times in s.
#pragma once

#include <cstddef>

#include "fusion/error_filter_options.h"

namespace twinspin {

/// How the grid points are spaced over [theta_min, theta_max].
enum class GridSpacing { kUniform, kGeometric };

/// Where the bank's filters linearise their step model.
///  * kCombined: once per step at the bank's combined estimate; every filter applies that
///    model with its predicted mean shifted to its own state to first order
///    (ErrorFilter::apply). One model build per step instead of M.
///  * kOwn: every filter builds its own model at its own estimate (M independent EKFs).
enum class BankLinearisation { kCombined, kOwn };

struct BankOptions {
  /// Number of filters M (1..kMaxBankSize). M = 1 is the single EKF at
  /// ErrorFilterOptions::theta, bit for bit.
  std::size_t size = 1;
  /// The grid over the prior of theta (MODEL.md §7: [0, 3e-3] deg/s^2/sqrt(Hz)).
  double theta_min = 0.0;
  double theta_max = 3e-3 * kDeg;
  GridSpacing spacing = GridSpacing::kUniform;  // geometric needs theta_min > 0
  BankLinearisation linearisation = BankLinearisation::kCombined;
  /// Forgetting: the log-weights decay as log mu <- exp(-dt / forgetting_time) log mu
  /// before each likelihood update, so the bank can follow a theta that changes; s,
  /// 0 = no forgetting.
  double forgetting_time = 0.0;
  /// Floor of every weight after normalisation (0 = none): no filter is ever written off.
  double weight_floor = 1e-12;
  /// A step whose pseudo-measurement NIS exceeds this in every filter (chi-square with 1
  /// degree of freedom; 30 has probability 4e-8) is an outlier for all of them: it does
  /// not move the weights.
  double outlier_nis = 30.0;
  /// Outliers in every filter for this long without a break = the likelihoods have
  /// collapsed (a fault): the bank resets (uniform weights, every filter restarts from
  /// the combined estimate with its covariance plus the initial one), s.
  double collapse_time = 1.0;
  /// The weights count as locked when their effective number 1 / sum(mu^2) is at most
  /// this (about two or three neighbouring grid points carry them).
  double locked_effective_count = 3.0;
};

}  // namespace twinspin
