// The single-IMU baseline: "what a user would buy instead" of the twin-turntable rig
// (MODEL.md §10: "more than 5x better than one MPU6050"). One body-fixed IMU whose
// sensor axes are the body axes (e.g. IMU A with its table stopped at 0).
//
// During the still period it averages the gyro and accelerometer readings; at its end it
// levels from the mean specific force with the given heading (MODEL.md §8), takes the
// turn-on gyro bias as mean gyro - C_n_b omega_ie_n (Earth rate removed with the levelled
// attitude), and from then on integrates (gyro - bias) with the AttitudeIntegrator
// (MODEL.md §6). No estimation of anything else: that is the point of the comparison.
#pragma once

#include "fusion/attitude.h"
#include "fusion/frames.h"

namespace twinspin {

class SingleImuBaseline {
 public:
  /// lat (rad), h (m), heading (rad, from config: the MPU6050 has no magnetometer),
  /// still_duration_s: length of the initial still period (s).
  SingleImuBaseline(const AttitudeOptions& options, double lat, double h, double heading, double still_duration_s);

  /// One interval of length dt (s) with the interval-mean gyro (rad/s) and accelerometer
  /// (m/s^2) readings in body axes. The sample that reaches the end of the still period
  /// (within half an interval) is the last one averaged. dt <= 0 (or NaN) is ignored.
  void step(const Vec3& gyro, const Vec3& acc, double dt);

  [[nodiscard]] bool initialised() const { return initialised_; }
  /// Before initialisation: levelled from the running mean (heading as given; identity
  /// pitch/roll before the first sample).
  [[nodiscard]] Quat q_b_n() const;
  [[nodiscard]] Euler euler() const;
  /// Turn-on gyro bias, rad/s (zero before initialisation).
  [[nodiscard]] Vec3 bias() const { return bias_; }

 private:
  void finish_alignment();

  AttitudeIntegrator integrator_;
  double lat_;
  double h_;
  double heading_;
  double still_duration_s_;
  double elapsed_s_ = 0.0;
  Vec3 gyro_sum_ = Vec3::Zero();  // sum of gyro * dt over the still period
  Vec3 acc_sum_ = Vec3::Zero();   // sum of acc * dt over the still period
  Vec3 bias_ = Vec3::Zero();
  bool initialised_ = false;
};

}  // namespace twinspin
