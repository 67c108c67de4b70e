#include "fusion/gravity_update.h"

#include <algorithm>

#include <Eigen/Geometry>

namespace twinspin {

void GravityAccumulator::add(const Vec3& f_n, const Vec3& omega_nb_b, double dt, double variance) {
  sum_ += f_n;
  variance_sum_ += variance;
  span_ += dt;
  max_rate_ = std::max(max_rate_, omega_nb_b.norm());
  ++n_;
}

void GravityAccumulator::correct(const Vec3& psi_hat) { sum_ -= psi_hat.cross(sum_); }

TiltMeasurement tilt_measurement(const Vec3& f_n_mean, const Vec3& psi_hat, double g) {
  // h(psi) = ((E + [[psi]]) [0, 0, g])_EN = (psi x [0, 0, g])_EN = [g psi_N, -g psi_E].
  TiltMeasurement m;
  m.H_psi << 0.0, g, 0.0, -g, 0.0, 0.0;
  for (int i = 0; i < 2; ++i) {
    m.H[i].setZero();
    m.H[i].segment<3>(state::kPsi) = m.H_psi.row(i);
  }
  m.innovation = f_n_mean.head<2>() - m.H_psi * psi_hat;
  return m;
}

Eigen::Vector2d tilt_measurement_exact(const Vec3& psi, double g) {
  const double a = psi.norm();
  const Mat3 R = a > 0.0 ? Mat3(Eigen::AngleAxisd(a, psi / a)) : Mat3::Identity();
  return (R * Vec3(0.0, 0.0, g)).head<2>();
}

bool AccelerationRejection::next(bool rejected, double dt) {
  // x-io Fusion (FusionAhrs.c): the trigger counts up per rejected sample and down by nine
  // per accepted one, clamped to [0, period]; above the timeout the accelerometer is used
  // and the timeout drops to 0 until the trigger is back at 0.
  trigger_ += rejected ? dt : -9.0 * dt;
  if (trigger_ > timeout_) {
    timeout_ = 0.0;
    recovering_ = true;
  } else {
    timeout_ = period_;
    recovering_ = false;
  }
  trigger_ = std::clamp(trigger_, 0.0, period_);
  return !rejected || recovering_;
}

}  // namespace twinspin
