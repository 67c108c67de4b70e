#include "sensors/truth_state.h"

namespace twinspin {

StateVec true_state(const TruthRow& t, const TruthConstants& c) {
  using namespace state;
  StateVec x;
  x(kPhiA) = t.phi_a;
  x(kPhiB) = t.phi_b;
  x.segment<9>(kCA) = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(c.C_a.data());
  x.segment<3>(kEpsA) = t.bias_a;
  x.segment<9>(kCB) = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(c.C_b.data());
  x.segment<3>(kEpsB) = t.bias_b;
  x(kDelta) = c.delta;
  // MODEL.md §11 (zero where not simulated), G in the filter's meaning (E - C) G_t
  // (fusion/rate_model.h).
  const Mat3 G_a = (Mat3::Identity() - c.C_a) * c.gs_a.value_or(Mat3::Zero());
  const Mat3 G_b = (Mat3::Identity() - c.C_b) * c.gs_b.value_or(Mat3::Zero());
  x.segment<9>(kGA) = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(G_a.data());
  x.segment<9>(kGB) = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(G_b.data());
  x(kTau) = c.tau_b ? *c.tau_b + c.tau_b_drift * t.t : 0.0;
  return x;
}

}  // namespace twinspin
