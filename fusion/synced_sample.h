// One synchronised sample of the rig (DATA-FORMATS.md, *.samples.csv).
//
// Sampling convention: gyro and accelerometer values are means over the interval
// (t_prev, t]; encoder angles are point samples at t. Readers of files that say
// "# imu_sampling: point" convert to interval means before anything else sees them.
#pragma once

#include "fusion/frames.h"

namespace twinspin {

struct SyncedSample {
  double t = 0.0;              // s, monotonic, strictly increasing
  Vec3 gyro_a = Vec3::Zero();  // rad/s, IMU A sensor axes sA, interval mean
  Vec3 acc_a = Vec3::Zero();   // m/s^2, IMU A sensor axes, interval mean
  Vec3 gyro_b = Vec3::Zero();  // rad/s, IMU B sensor axes sB
  Vec3 acc_b = Vec3::Zero();   // m/s^2
  double enc_a = 0.0;          // rad, raw encoder A reading at t (before calibration)
  double enc_b = 0.0;          // rad
  double temp_a = 0.0;         // degC (NaN where not given)
  double temp_b = 0.0;         // degC
  bool valid_a = true;         // false where IMU A's sample is missing or bad
  bool valid_b = true;
};

}  // namespace twinspin
