#include "fusion/gravity_updater.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace twinspin {

using namespace state;

GravityUpdater::GravityUpdater(const GravityUpdateOptions& options, double gravity)
    : options_(options), gravity_(gravity), rejection_(options.recovery_period) {}

void GravityUpdater::restart() {
  sum_.reset();
  rejection_.reset();
}

void GravityUpdater::update(GridBank& bank, bool still, double alignment_floor) {
  // gravity_update.h: the mean f^_n of the interval against gravity, with x-io Fusion's
  // acceleration rejection and recovery.
  const GravityUpdateOptions& o = options_;
  const double span = sum_.span();
  const Vec3 f = sum_.mean();
  const bool level = std::abs(f.norm() - gravity_) < o.gravity_tolerance && sum_.max_rate() < o.max_rate;
  // Moving, the acceleration within the rejection angle is in the noise too, and a large
  // tilt sigma does not open the gate (acceleration and tilt look alike; the recovery path
  // covers a real tilt error).
  const double allowance2 =
      o.accel_allowance * o.accel_allowance + (still ? 0.0 : o.moving_allowance * o.moving_allowance);
  const double R = sum_.mean_variance() + allowance2;
  sum_.reset();
  if (!level) {
    ++counts_.skipped;
    return;
  }
  const Mat3 P_psi = bank.psi_covariance();
  const double tilt_var = std::max(P_psi(0, 0), P_psi(1, 1));
  if (!(std::max(tilt_var, P_psi(2, 2)) <= o.max_attitude_sigma * o.max_attitude_sigma)) {
    ++counts_.skipped;
    return;
  }
  const TiltMeasurement m = tilt_measurement(f, bank.x().segment<3>(kPsi), gravity_);
  const Eigen::Matrix2d S = m.H_psi * P_psi * m.H_psi.transpose() + R * Eigen::Matrix2d::Identity();
  const double nis = m.innovation.dot(S.ldlt().solve(m.innovation));
  const double tilt_sigma = std::sqrt(std::max(0.0, tilt_var));
  const double angle = m.innovation.norm() / gravity_;
  const bool rejected = nis > o.nis_gate || angle > (still ? std::max(o.rejection, 3.0 * tilt_sigma) : o.rejection);
  if (!rejection_.next(rejected, span)) {
    ++counts_.rejected;
    return;
  }
  if (rejected) {
    // Recovery: the disagreement has lasted; it is taken for an attitude error, and the
    // tilt covariance widened so that it explains it.
    const double q = angle * angle;
    bank.inflate_attitude(Eigen::Vector3d(q, q, 0.0).asDiagonal());
    ++counts_.recovered;
  }
  // The accelerometer biases left after the alignment are constant, not white: the tilt
  // from gravity is no better than they allow (the alignment fit's bias sigma / g, else
  // the levelling sigma). R grows so that the tilt sigma stays at that floor.
  const double floor = std::max(o.tilt_sigma_floor, alignment_floor);
  const double p = std::max(tilt_var, P_psi(0, 0) + P_psi(1, 1) - tilt_var) + (rejected ? angle * angle : 0.0);
  const double f2 = floor * floor;
  if (!(p > f2)) {
    ++counts_.skipped;
    return;
  }
  const double R_floor = std::max(R, gravity_ * gravity_ * p * f2 / (p - f2));
  const std::array<double, 2> nu = {m.innovation(0), m.innovation(1)};
  bank.update_scalars(m.H, nu, R_floor, std::numeric_limits<double>::infinity());  // (gated above)
  ++counts_.used;
}

}  // namespace twinspin
