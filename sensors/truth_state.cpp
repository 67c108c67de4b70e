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
  return x;
}

}  // namespace twinspin
