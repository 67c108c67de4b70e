// The GNSS-aided mode of MODEL.md §8, eq. (7): its options and the gate. The filter side
// (velocity-error states) is in error_filter.h, the buffering of fixes against the
// filter's lag and the mode switching in twin_estimator.h. SI units inside.
#pragma once

#include <Eigen/Core>

namespace twinspin {

struct GnssOptions {
  /// A fix whose reported velocity accuracy (GnssFix::sigma_v) is worse than this is
  /// rejected (counted), m/s.
  double max_sigma_v = 1.0;
  /// The velocity sigma per component used when a fix does not report one, m/s.
  double default_sigma_v = 0.3;
  /// Chi-square gate of the 2-dof velocity innovation NIS; 13.8 is the 99.9 % point.
  double nis_gate = 13.8;
  /// No accepted fix for this long (sample time) ends the aided mode, s.
  double timeout = 2.0;
  /// While aided, the vertical transport rate v_E tan(lat) / R_lambda uses the aided east
  /// velocity (AttitudeOptions::vertical_transport_from_accelerometers is for the
  /// unaided velocity).
  bool vertical_transport = true;
};

/// NIS of the velocity innovation nu (m/s) with the predicted dV covariance P_dv and
/// measurement variance R per component: nu^T (P_dv + R E)^-1 nu.
inline double velocity_nis(const Eigen::Vector2d& nu, const Eigen::Matrix2d& P_dv, double R) {
  const Eigen::Matrix2d S = P_dv + R * Eigen::Matrix2d::Identity();
  const double det = S(0, 0) * S(1, 1) - S(0, 1) * S(1, 0);
  const Eigen::Vector2d w(S(1, 1) * nu(0) - S(0, 1) * nu(1), -S(1, 0) * nu(0) + S(0, 0) * nu(1));
  return nu.dot(w) / det;
}

}  // namespace twinspin
