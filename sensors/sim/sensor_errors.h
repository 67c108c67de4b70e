// The constant sensor errors of one run (MODEL.md §4, Table 1) and how they are drawn.
#pragma once

#include <numbers>

#include "fusion/truth_model.h"
#include "sensors/sim/normal_stream.h"

namespace twinspin::sim {

/// 1-sigma of the per-run draws; defaults: Table 1, "after turn-on alignment".
struct ImuErrorSigmas {
  double gyro_bias = 0.01 * std::numbers::pi / 180.0;    // rad/s, initial bias per axis
  double misalignment = 1.0 * std::numbers::pi / 180.0;  // rad, each of the 6 angles
  double scale = 0.002;                                  // -, each of the 3 scale errors
  double accel_bias = 0.05;                              // m/s^2 per axis
};

/// One IMU's constant errors (and its initial gyro bias).
struct ImuErrors {
  Vec3 gyro_bias0 = Vec3::Zero();  // rad/s, eps at t = 0 (then a random walk)
  Misalignment misalignment;       // rad
  Vec3 scale = Vec3::Zero();       // -, diagonal of dK
  Vec3 accel_bias = Vec3::Zero();  // m/s^2

  /// M = (E + dK) C_p_s (fusion/truth_model.h).
  [[nodiscard]] Mat3 forward() const { return gyro_forward_matrix(scale, misalignment); }
};

/// Draw one IMU's errors: gyro bias (x, y, z), misalignment (x_y, x_z, y_x, y_z, z_x,
/// z_y), scale (x, y, z), accel bias (x, y, z), in this order — 15 normals.
[[nodiscard]] ImuErrors draw_imu_errors(NormalStream& rng, const ImuErrorSigmas& sigmas);

}  // namespace twinspin::sim
