// The sensor truth model of MODEL.md §4, eq. (1): what each IMU reads for a given body
// motion, table motion and set of sensor errors. Pure functions; the simulator uses them
// and the tests differentiate them to check the filter's F and G rows.
#pragma once

#include <Eigen/Core>

#include "fusion/frames.h"

namespace twinspin {

using Vec6 = Eigen::Matrix<double, 6, 1>;

/// Misalignment angles of one IMU's gyro axes against its platform, rad (MODEL.md §4).
/// Lower index = sensor axis, upper index = the axis it is turned about.
struct Misalignment {
  double x_y = 0.0;  // alpha_x^y
  double x_z = 0.0;  // alpha_x^z
  double y_x = 0.0;  // alpha_y^x
  double y_z = 0.0;  // alpha_y^z
  double z_x = 0.0;  // alpha_z^x
  double z_y = 0.0;  // alpha_z^y
};

/// C_p_s = [1 ax^z -ax^y; -ay^z 1 ay^x; az^y -az^x 1]   (MODEL.md §4).
Mat3 C_p_s_from_misalignment(const Misalignment& m);

/// The constant part of one IMU's gyro errors: M = (E + dK) C_p_s, the "forward" matrix
/// mapping the platform-frame rate to the reading (before bias and noise).
Mat3 gyro_forward_matrix(const Vec3& scale_error, const Misalignment& m);

/// The filter's C for a forward matrix M: C = E - M^{-1} (MODEL.md §5, "What C_A means").
Mat3 filter_C_from_forward(const Mat3& M);
/// Inverse of filter_C_from_forward: M = (E - C)^{-1}.
Mat3 forward_from_filter_C(const Mat3& C);

/// IMU A gyro: J_A = M_A C_b_pA (omega_ib_b + [0, phiA_dot, 0]) + eps_A   (eq. (1), noise-free).
Vec3 gyro_a_reading(const Vec3& omega_ib_b, double phi_a, double phi_a_dot, const Mat3& M_a, const Vec3& eps_a);
/// IMU B gyro: J_B = M_B C~_b_pB C_delta (omega_ib_b + C_delta^T [phiB_dot, 0, 0]) + eps_B.
Vec3 gyro_b_reading(const Vec3& omega_ib_b, double phi_b, double phi_b_dot, double delta, const Mat3& M_b,
                    const Vec3& eps_b);
/// Accelerometers: f_A = C_b_pA f_ib_b + da_A; f_B = C_b_pB f_ib_b + da_B (no misalignment,
/// no lever arm, MODEL.md §4). f_ib_b is the specific force a - g in body axes, m/s^2.
Vec3 accel_a_reading(const Vec3& f_ib_b, double phi_a, const Vec3& bias_a);
Vec3 accel_b_reading(const Vec3& f_ib_b, double phi_b, double delta, const Vec3& bias_b);

}  // namespace twinspin
