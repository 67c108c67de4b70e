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
  // atan2, not asin: asin(s) near s = ±1 loses half the digits (1.5e-8 rad at ±90°).
  const double c_pitch = std::hypot(C(2, 0), C(2, 2));
  e.pitch = std::atan2(C(2, 1), c_pitch);
  // Near ±90° roll comes from two tiny elements and is ill-determined (only psi ∓ gamma
  // is defined there); exactly there the whole angle goes into heading (roll = 0).
  e.roll = c_pitch > 1e-12 ? std::atan2(-C(2, 0), C(2, 2)) : 0.0;
  // Heading as the best-fitting R_z(-psi) to C (R_x(theta) R_y(gamma))^T: the same as
  // atan2(C(0,1), C(1,1)) away from ±90°, and consistent with the roll just chosen
  // (whatever its error) near ±90°, so that the angles reproduce C to rounding error.
  const Mat3 X = C * (R_x(e.pitch) * R_y(e.roll)).transpose();
  e.heading = wrap_pi(std::atan2(X(0, 1) - X(1, 0), X(0, 0) + X(1, 1)));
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
