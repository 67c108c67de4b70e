#include "sensors/sim/kinematics.h"

#include <cmath>

#include "fusion/earth.h"

namespace twinspin::sim {

Vec3 omega_nb_b_from_euler_rates(const Euler& euler, const Euler& euler_rate) {
  // The product of the header written out:
  //   u = R_x(theta)^T [0, 0, -psi_dot] + [theta_dot, 0, 0] = [theta_dot, -s_th psi_dot, -c_th psi_dot],
  //   omega = R_y(gamma)^T u + [0, gamma_dot, 0],  R_y(gamma)^T = [c_g 0 -s_g; 0 1 0; s_g 0 c_g].
  const double sg = std::sin(euler.roll), cg = std::cos(euler.roll);
  const double st = std::sin(euler.pitch), ct = std::cos(euler.pitch);
  const Vec3 u(euler_rate.pitch, -st * euler_rate.heading, -ct * euler_rate.heading);
  return Vec3(cg * u.x() - sg * u.z(), u.y() + euler_rate.roll, sg * u.x() + cg * u.z());
}

Vec3 position_rate(const Position& p, const Vec3& v_n) {
  const double r_phi = earth::meridian_radius(p.lat) + p.h;
  const double r_lambda = earth::prime_vertical_radius(p.lat) + p.h;
  return Vec3(v_n.y() / r_phi, v_n.x() / (r_lambda * std::cos(p.lat)), v_n.z());
}

BodyKinematics body_kinematics(const MotionState& m, const Position& p) {
  BodyKinematics k;
  k.C_b_n = C_b_n_from_euler(m.euler);
  k.omega_nb_b = omega_nb_b_from_euler_rates(m.euler, m.euler_rate);
  const Vec3 w_ie = earth::omega_ie_n(p.lat);
  const Vec3 w_en = earth::omega_en_n(p.lat, p.h, m.v_n);
  const Mat3 C_n_b = k.C_b_n.transpose();
  k.omega_ib_b = k.omega_nb_b + C_n_b * (w_ie + w_en);
  k.f_ib_b = C_n_b * (m.v_n_dot + (2.0 * w_ie + w_en).cross(m.v_n) - earth::gravity_n(p.lat, p.h));
  return k;
}

}  // namespace twinspin::sim
