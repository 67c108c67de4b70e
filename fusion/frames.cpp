#include "fusion/frames.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace twinspin {

Mat3 R_x(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 m;
  m << 1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c;
  return m;
}

Mat3 R_y(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 m;
  m << c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c;
  return m;
}

Mat3 R_z(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 m;
  m << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
  return m;
}

Mat3 C_b_n_from_euler(const Euler& e) { return R_z(-e.heading) * R_x(e.pitch) * R_y(e.roll); }

Euler euler_from_C_b_n(const Mat3& C) {
  // Row 3 of R_z(-psi) R_x(theta) R_y(gamma) is [-c(theta)s(gamma), s(theta), c(theta)c(gamma)];
  // column 2 (body forward in ENU) is [s(psi)c(theta), c(psi)c(theta), s(theta)].
  Euler e;
  const double s_pitch = std::clamp(C(2, 1), -1.0, 1.0);
  e.pitch = std::asin(s_pitch);
  const double c_pitch = std::hypot(C(2, 0), C(2, 2));
  if (c_pitch > 1e-9) {
    e.roll = std::atan2(-C(2, 0), C(2, 2));
    e.heading = std::atan2(C(0, 1), C(1, 1));
  } else {
    // Gimbal lock: C = R_z(-psi) R_x(±pi/2) R_y(gamma); only psi ∓ gamma is defined.
    e.roll = 0.0;
    e.heading = std::atan2(-C(1, 0), C(0, 0));
  }
  e.heading = wrap_pi(e.heading);
  return e;
}

Quat q_b_n_from_euler(const Euler& e) {
  // Same product as C_b_n_from_euler, composed as quaternions.
  const Quat qz(Eigen::AngleAxisd(-e.heading, Vec3::UnitZ()));
  const Quat qx(Eigen::AngleAxisd(e.pitch, Vec3::UnitX()));
  const Quat qy(Eigen::AngleAxisd(e.roll, Vec3::UnitY()));
  Quat q = qz * qx * qy;
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

Euler euler_from_q_b_n(const Quat& q_b_n) { return euler_from_C_b_n(q_b_n.normalized().toRotationMatrix()); }

Quat quat_from_rotvec(const Vec3& rv) {
  const double angle = rv.norm();
  if (angle < 1e-8) {
    // Taylor series of cos(a/2), sin(a/2)/a to the order that stays exact in double.
    const double a2 = angle * angle;
    const double k = 0.5 - a2 / 48.0;
    return Quat(1.0 - a2 / 8.0, k * rv.x(), k * rv.y(), k * rv.z()).normalized();
  }
  const double k = std::sin(0.5 * angle) / angle;
  return Quat(std::cos(0.5 * angle), k * rv.x(), k * rv.y(), k * rv.z());
}

Vec3 rotvec_from_quat(const Quat& q_in) {
  Quat q = q_in.normalized();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Vec3 v = q.vec();
  const double s = v.norm();
  if (s < 1e-12) return 2.0 * v;
  const double angle = 2.0 * std::atan2(s, q.w());
  return v * (angle / s);
}

double wrap_pi(double a) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  a = std::fmod(a, two_pi);
  if (a <= -std::numbers::pi) a += two_pi;
  if (a > std::numbers::pi) a -= two_pi;
  return a;
}

Mat3 C_b_pA(double phi_a) { return R_y(-phi_a); }

Mat3 dC_b_pA(double phi_a) {
  const double c = std::cos(phi_a), s = std::sin(phi_a);
  Mat3 m;
  m << -s, 0.0, -c, 0.0, 0.0, 0.0, c, 0.0, -s;
  return m;
}

Mat3 C_b_pB_tilde(double phi_b) { return R_x(-phi_b); }

Mat3 dC_b_pB_tilde(double phi_b) {
  const double c = std::cos(phi_b), s = std::sin(phi_b);
  Mat3 m;
  m << 0.0, 0.0, 0.0, 0.0, -s, c, 0.0, -c, -s;
  return m;
}

Mat3 C_delta(double delta) { return R_z(delta).transpose(); }

Mat3 C_b_pB(double phi_b, double delta) { return C_b_pB_tilde(phi_b) * C_delta(delta); }

}  // namespace twinspin
