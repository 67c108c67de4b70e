// What a simulation knows (DATA-FORMATS.md, *.truth.csv and *.truth.yaml).
#pragma once

#include <optional>

#include "fusion/frames.h"

namespace twinspin {

/// One row of *.truth.csv, at the same time stamp as the matching samples row.
struct TruthRow {
  double t = 0.0;                 // s
  Euler euler;                    // rad
  Quat q_b_n = Quat::Identity();  // true q_b_n
  double phi_a = 0.0;             // rad, true table angles
  double phi_b = 0.0;
  Vec3 bias_a = Vec3::Zero();  // rad/s, true gyro biases eps_A, eps_B
  Vec3 bias_b = Vec3::Zero();
  std::optional<Vec3> v_n;  // m/s ENU, optional column set v_e, v_n, v_u
};

/// The constant true errors (*.truth.yaml). C_A, C_B are in the filter's meaning
/// C = E - M^{-1} (MODEL.md §5); the forward matrices M = (E + dK) C_p_s are kept too.
struct TruthConstants {
  Mat3 C_a = Mat3::Zero();
  Mat3 C_b = Mat3::Zero();
  Mat3 forward_a = Mat3::Identity();
  Mat3 forward_b = Mat3::Identity();
  double delta = 0.0;              // rad
  Vec3 acc_bias_a = Vec3::Zero();  // m/s^2
  Vec3 acc_bias_b = Vec3::Zero();
  double theta = 0.0;  // rad/s^2/sqrt(Hz), bias random-walk intensity
  // The real-rig errors of MODEL.md §11, when simulated (keys gs_a_RC, gs_b_RC, tau_b):
  std::optional<Mat3> gs_a;  // rad/s per m/s^2, gyro g-sensitivity G_A (row: gyro axis, column: force axis)
  std::optional<Mat3> gs_b;
  std::optional<double> tau_b;  // s, time offset of IMU B at t = 0 (positive: its data later than its stamp)
  double tau_b_drift = 0.0;     // s/s, tau_b(t) = tau_b + tau_b_drift t (key tau_b_drift, with tau_b only)
};

}  // namespace twinspin
