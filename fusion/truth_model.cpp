#include "fusion/truth_model.h"

#include <Eigen/LU>

namespace twinspin {

Mat3 C_p_s_from_misalignment(const Misalignment& m) {
  Mat3 c;
  c << 1.0, m.x_z, -m.x_y, -m.y_z, 1.0, m.y_x, m.z_y, -m.z_x, 1.0;
  return c;
}

Mat3 gyro_forward_matrix(const Vec3& scale_error, const Misalignment& m) {
  return (Mat3::Identity() + scale_error.asDiagonal().toDenseMatrix()) * C_p_s_from_misalignment(m);
}

Mat3 filter_C_from_forward(const Mat3& M) { return Mat3::Identity() - M.inverse(); }

Mat3 forward_from_filter_C(const Mat3& C) { return (Mat3::Identity() - C).inverse(); }

Vec3 gyro_a_reading(const Vec3& omega_ib_b, double phi_a, double phi_a_dot, const Mat3& M_a, const Vec3& eps_a) {
  return M_a * C_b_pA(phi_a) * (omega_ib_b + Vec3(0.0, phi_a_dot, 0.0)) + eps_a;
}

Vec3 gyro_b_reading(const Vec3& omega_ib_b, double phi_b, double phi_b_dot, double delta, const Mat3& M_b,
                    const Vec3& eps_b) {
  const Mat3 c_delta = C_delta(delta);
  return M_b * C_b_pB_tilde(phi_b) * c_delta * (omega_ib_b + c_delta.transpose() * Vec3(phi_b_dot, 0.0, 0.0)) + eps_b;
}

Vec3 accel_a_reading(const Vec3& f_ib_b, double phi_a, const Vec3& bias_a) { return C_b_pA(phi_a) * f_ib_b + bias_a; }

Vec3 accel_b_reading(const Vec3& f_ib_b, double phi_b, double delta, const Vec3& bias_b) {
  return C_b_pB(phi_b, delta) * f_ib_b + bias_b;
}

}  // namespace twinspin
