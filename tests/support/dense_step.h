// The straightforward dense implementation of one error-filter step (MODEL.md §5): the
// oracle the structured step is tested against, and its speed reference in bench/.
#pragma once

#include <Eigen/LU>

#include "fusion/error_filter.h"

namespace twinspin::testing {

/// The prediction of a model: P^- = Phi P Phi^T + Q with the full kNF x kNF Phi.
inline FilterMat dense_prediction(const StepModel& m, const FilterMat& P0, const FilterInput& in,
                                  const ErrorFilterOptions& options) {
  using namespace state;
  FilterMat Phi = FilterMat::Identity();
  FilterMat Q = FilterMat::Zero();
  for (int i = 0; i < m.n_dyn; ++i) {
    Phi.row(kDynIndex[i]) = m.A_rows.row(i);
    for (int j = 0; j < m.n_dyn; ++j) Q(kDynIndex[i], kDynIndex[j]) = m.Q_dyn(i, j);
  }
  for (int i = 0; i < 3; ++i) Q(kEpsA + i, kEpsA + i) = Q(kEpsB + i, kEpsB + i) = options.theta * options.theta * in.dt;
  if (in.velocity_active) {
    for (int i = 0; i < 2; ++i)
      Q(kDA + i, kDA + i) = options.accel_bias_random_walk * options.accel_bias_random_walk * in.dt;
  }
  return Phi * P0 * Phi.transpose() + Q;
}

/// P^- = Phi P Phi^T + Q with the full kNF x kNF Phi, then one joint update of
/// z = [0 (pseudo-measurement), enc_a, enc_b] with the cross-covariance S.
inline void dense_step(const FilterVec& x0, const FilterMat& P0, const FilterInput& in,
                       const ErrorFilterOptions& options, FilterVec& x, FilterMat& P) {
  using namespace state;
  const StepModel m = build_step_model(x0, in, options);
  const FilterMat Pm = dense_prediction(m, P0, in, options);
  FilterVec xm = x0;
  xm(kPhiA) = m.phi_next(0);
  xm(kPhiB) = m.phi_next(1);
  xm.segment<3>(kPsi) += m.psi_shift;
  if (in.velocity_active) xm.segment<2>(kDV) = m.dv_next;

  Eigen::Matrix<double, 3, kNF> H = Eigen::Matrix<double, 3, kNF>::Zero();
  H.row(0) = m.H_pseudo;
  H(1, kPhiA) = 1.0;
  H(2, kPhiB) = 1.0;
  const double Renc = ErrorFilter(options).encoder_variance();
  const Eigen::Matrix3d R = Eigen::Vector3d(m.R_pseudo, Renc, Renc).asDiagonal();
  Eigen::Matrix<double, kNF, 3> S = Eigen::Matrix<double, kNF, 3>::Zero();
  for (int i = 0; i < m.n_dyn; ++i) S(kDynIndex[i], 0) = m.S_cross(i);
  const Eigen::Vector3d nu(-m.pseudo_residual, wrap_pi(in.enc_a - xm(kPhiA)), wrap_pi(in.enc_b - xm(kPhiB)));
  const Eigen::Matrix3d Sig = H * Pm * H.transpose() + H * S + S.transpose() * H.transpose() + R;
  const Eigen::Matrix<double, kNF, 3> K = (Pm * H.transpose() + S) * Sig.inverse();
  x = xm + K * nu;
  P = Pm - K * Sig * K.transpose();
}

/// The GNSS velocity update z = dV + n (MODEL.md §8) as one joint 2-dimensional update.
inline void dense_velocity_update(FilterVec& x, FilterMat& P, const Eigen::Vector2d& z, double R) {
  using namespace state;
  Eigen::Matrix<double, 2, kNF> H = Eigen::Matrix<double, 2, kNF>::Zero();
  H(0, kDV) = H(1, kDV + 1) = 1.0;
  const Eigen::Matrix2d S = H * P * H.transpose() + R * Eigen::Matrix2d::Identity();
  const Eigen::Matrix<double, kNF, 2> K = P * H.transpose() * S.inverse();
  x += K * (z - H * x);
  P = P - K * S * K.transpose();
}

}  // namespace twinspin::testing
