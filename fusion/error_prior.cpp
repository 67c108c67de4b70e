#include "fusion/error_prior.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

namespace twinspin {

using namespace state;

ErrorPrior aged(const ErrorPrior& prior, double age_s, double theta_floor) {
  ErrorPrior p = prior;
  const double theta = std::max(prior.theta, theta_floor);
  const double q = theta * theta * std::max(age_s, 0.0);  // MODEL.md §4: eps_dot = theta w
  for (int i = 0; i < 3; ++i) {
    p.P(kEpsA + i, kEpsA + i) += q;
    p.P(kEpsB + i, kEpsB + i) += q;
  }
  return p;
}

namespace {

/// The largest |estimate| and 1-sigma of n states from `first`.
bool within(const ErrorPrior& p, int first, int n, double bound) {
  for (int i = first; i < first + n; ++i) {
    if (std::abs(p.x(i)) > bound || p.P(i, i) > bound * bound) return false;
  }
  return true;
}

bool positive_semi_definite(const StateMat& P) {
  using Block = Eigen::Matrix<double, kNErr, kNErr>;
  const Block b = P.block<kNErr, kNErr>(kErr, kErr);
  const Eigen::SelfAdjointEigenSolver<Block> eig(b, Eigen::EigenvaluesOnly);
  if (eig.info() != Eigen::Success) return false;
  // Round-off of a PSD matrix gives eigenvalues down to about -n eps max|P|.
  return eig.eigenvalues().minCoeff() >= -1e-12 * (1.0 + b.cwiseAbs().maxCoeff());
}

}  // namespace

bool usable(const ErrorPrior& prior, const char** why) {
  const PriorBounds& bounds = kPriorBounds;
  const char* reason = nullptr;
  if (!prior.x.allFinite()) {
    reason = "state not finite";
  } else if (!prior.P.allFinite()) {
    reason = "covariance not finite";
  } else if ((prior.P - prior.P.transpose()).cwiseAbs().maxCoeff() > 1e-9 * (1.0 + prior.P.cwiseAbs().maxCoeff())) {
    reason = "covariance not symmetric";
  } else if ((prior.P.diagonal().array() < 0.0).any()) {
    reason = "covariance has a negative variance";
  } else if (!positive_semi_definite(prior.P)) {
    reason = "covariance not positive semi-definite";
  } else if (!(std::isfinite(prior.theta) && prior.theta >= 0.0 && std::isfinite(prior.sigma_theta) &&
               prior.sigma_theta >= 0.0)) {
    reason = "theta or its sigma negative or not finite";
  } else if (!prior.accel_bias_a.allFinite() || !prior.accel_bias_b.allFinite()) {
    reason = "accelerometer bias not finite";
  } else if (!within(prior, kEpsA, 3, bounds.gyro_bias) || !within(prior, kEpsB, 3, bounds.gyro_bias)) {
    reason = "gyro bias or its sigma beyond 0.7 rad/s";
  } else if (!within(prior, kCA, 9, bounds.scale_misalignment) || !within(prior, kCB, 9, bounds.scale_misalignment)) {
    reason = "scale factor or misalignment (C_A, C_B) or its sigma beyond 0.1";
  } else if (!within(prior, kDelta, 1, bounds.delta)) {
    reason = "angle delta or its sigma beyond 0.2 rad";
  } else if (!within(prior, kGA, 18, bounds.g_sensitivity)) {
    reason = "gyro g-sensitivity (G_A, G_B) or its sigma beyond 10 deg/s/g";
  } else if (!within(prior, kTau, 1, bounds.time_offset)) {
    reason = "time offset tau_b or its sigma beyond 0.1 s";
  } else if (prior.theta > bounds.theta || prior.sigma_theta > bounds.theta) {
    reason = "theta or its sigma beyond 1e-3 rad/s^2/sqrt(Hz)";
  } else if (prior.accel_bias_a.cwiseAbs().maxCoeff() > bounds.accel_bias ||
             prior.accel_bias_b.cwiseAbs().maxCoeff() > bounds.accel_bias) {
    reason = "accelerometer bias beyond 5 m/s^2";
  }
  if (why != nullptr) *why = reason != nullptr ? reason : "";
  return reason == nullptr;
}

}  // namespace twinspin
