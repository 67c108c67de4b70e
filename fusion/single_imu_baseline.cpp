#include "fusion/single_imu_baseline.h"

#include "fusion/earth.h"

namespace twinspin {

SingleImuBaseline::SingleImuBaseline(const AttitudeOptions& options, double lat, double h, double heading,
                                     double still_duration_s)
    : integrator_(options), lat_(lat), h_(h), heading_(heading), still_duration_s_(still_duration_s) {
  integrator_.init(q_b_n_from_euler(Euler{heading, 0.0, 0.0}), lat, h);
}

void SingleImuBaseline::step(const Vec3& gyro, const Vec3& acc, double dt) {
  if (!(dt > 0.0)) return;
  if (initialised_) {
    integrator_.step(gyro - bias_, acc, dt);
    return;
  }
  // Readings are interval means, so the time-weighted mean is the mean over the period.
  gyro_sum_ += gyro * dt;
  acc_sum_ += acc * dt;
  elapsed_s_ += dt;
  if (elapsed_s_ >= still_duration_s_ - 0.5 * dt) finish_alignment();
}

void SingleImuBaseline::finish_alignment() {
  const Vec3 gyro_mean = gyro_sum_ / elapsed_s_;
  const Vec3 acc_mean = acc_sum_ / elapsed_s_;
  // Pitch and roll from gravity, heading given (MODEL.md §8, alignment mode).
  const Quat q_b_n = q_b_n_from_euler(level_from_accelerometers(acc_mean, heading_));
  // At rest omega_ib_b = C_n_b omega_ie_n (MODEL.md §4: the gyros see Earth rate).
  bias_ = gyro_mean - q_b_n.conjugate() * earth::omega_ie_n(lat_);
  integrator_.init(q_b_n, lat_, h_);
  initialised_ = true;
}

Quat SingleImuBaseline::q_b_n() const {
  if (initialised_ || !(elapsed_s_ > 0.0)) return integrator_.q_b_n();
  return q_b_n_from_euler(level_from_accelerometers(acc_sum_ / elapsed_s_, heading_));
}

Euler SingleImuBaseline::euler() const { return euler_from_q_b_n(q_b_n()); }

}  // namespace twinspin
