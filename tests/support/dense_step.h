// The straightforward dense implementation of one error-filter step (MODEL.md §5): the
// oracle the structured step is tested against, and its speed reference in bench/.
#pragma once

#include <Eigen/LU>

#include "fusion/error_filter.h"

namespace twinspin::testing {

/// P^- = Phi P Phi^T + Q with the full 27x27 Phi, then one joint update of
/// z = [0 (pseudo-measurement), enc_a, enc_b] with the cross-covariance S.
inline void dense_step(const StateVec& x0, const StateMat& P0, const FilterInput& in, const ErrorFilterOptions& options,
                       StateVec& x, StateMat& P) {
  using namespace state;
  const StepModel m = build_step_model(x0, in, options);
  StateMat Phi = StateMat::Identity();
  Phi.block<2, kN>(kPhiA, 0) = m.A_rows;
  StateMat Q = StateMat::Zero();
  Q.block<2, 2>(kPhiA, kPhiA) = m.Q_phi;
  for (int i = 0; i < 3; ++i) Q(kEpsA + i, kEpsA + i) = Q(kEpsB + i, kEpsB + i) = m.q_bias;
  const StateMat Pm = Phi * P0 * Phi.transpose() + Q;
  StateVec xm = x0;
  xm(kPhiA) = m.phi_next(0);
  xm(kPhiB) = m.phi_next(1);

  Eigen::Matrix<double, 3, kN> H = Eigen::Matrix<double, 3, kN>::Zero();
  H.row(0) = m.H_pseudo;
  H(1, kPhiA) = 1.0;
  H(2, kPhiB) = 1.0;
  const double Renc = ErrorFilter(options).encoder_variance();
  const Eigen::Matrix3d R = Eigen::Vector3d(m.R_pseudo, Renc, Renc).asDiagonal();
  Eigen::Matrix<double, kN, 3> S = Eigen::Matrix<double, kN, 3>::Zero();
  S.block<2, 1>(kPhiA, 0) = m.S_cross;
  const Eigen::Vector3d nu(-m.pseudo_residual, wrap_pi(in.enc_a - xm(kPhiA)), wrap_pi(in.enc_b - xm(kPhiB)));
  const Eigen::Matrix3d Sig = H * Pm * H.transpose() + H * S + S.transpose() * H.transpose() + R;
  const Eigen::Matrix<double, kN, 3> K = (Pm * H.transpose() + S) * Sig.inverse();
  x = xm + K * nu;
  P = Pm - K * Sig * K.transpose();
}

}  // namespace twinspin::testing
