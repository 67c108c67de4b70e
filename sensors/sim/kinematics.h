// Truth kinematics of the body: body rates from Euler rates, the inertial body rate, the
// specific force, and the position rate. Pure functions (MODEL.md §2 conventions).
#pragma once

#include "fusion/frames.h"
#include "sensors/sim/motion_profile.h"

namespace twinspin::sim {

/// Geodetic position: latitude and longitude in rad, height in m.
struct Position {
  double lat = 0.0;
  double lon = 0.0;
  double h = 0.0;
};

/// omega_nb_b (rad/s) for C_b_n = R_z(-psi) R_x(theta) R_y(gamma) and the Euler rates:
/// dC_b_n/dt = C_b_n [[omega_nb_b]] gives
///   omega_nb_b = R_y(gamma)^T R_x(theta)^T [0, 0, -psi_dot] + R_y(gamma)^T [theta_dot, 0, 0]
///                + [0, gamma_dot, 0].
[[nodiscard]] Vec3 omega_nb_b_from_euler_rates(const Euler& euler, const Euler& euler_rate);

/// d(lat, lon, h)/dt for velocity v_n (ENU, m/s): [v_N/(R_phi+h), v_E/((R_lambda+h) cos lat), v_U].
[[nodiscard]] Vec3 position_rate(const Position& p, const Vec3& v_n);

struct BodyKinematics {
  Mat3 C_b_n = Mat3::Identity();
  Vec3 omega_nb_b = Vec3::Zero();  // rad/s, body against the navigation frame
  Vec3 omega_ib_b = Vec3::Zero();  // rad/s, body against inertial space (what a gyro sees)
  Vec3 f_ib_b = Vec3::Zero();      // m/s^2, specific force in body axes (what an accelerometer sees)
};

/// omega_ib_b = omega_nb_b + C_n_b (omega_ie_n + omega_en_n);
/// f_ib_b = C_n_b (dv_n/dt + (2 omega_ie_n + omega_en_n) x v_n - g_n)   (g_n: normal gravity).
[[nodiscard]] BodyKinematics body_kinematics(const MotionState& m, const Position& p);

}  // namespace twinspin::sim
