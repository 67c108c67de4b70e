#include "fusion/error_prior.h"

#include <algorithm>
#include <cmath>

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

bool usable(const ErrorPrior& prior, const char** why) {
  const char* reason = nullptr;
  if (!prior.x.allFinite()) {
    reason = "state not finite";
  } else if (!prior.P.allFinite()) {
    reason = "covariance not finite";
  } else if ((prior.P - prior.P.transpose()).cwiseAbs().maxCoeff() > 1e-9 * (1.0 + prior.P.cwiseAbs().maxCoeff())) {
    reason = "covariance not symmetric";
  } else if ((prior.P.diagonal().array() < 0.0).any()) {
    reason = "covariance has a negative variance";
  } else if (!(std::isfinite(prior.theta) && prior.theta >= 0.0 && std::isfinite(prior.sigma_theta) &&
               prior.sigma_theta >= 0.0)) {
    reason = "theta or its sigma negative or not finite";
  } else if (!prior.accel_bias_a.allFinite() || !prior.accel_bias_b.allFinite()) {
    reason = "accelerometer bias not finite";
  }
  if (why != nullptr) *why = reason != nullptr ? reason : "";
  return reason == nullptr;
}

}  // namespace twinspin
