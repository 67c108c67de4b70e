// Frames, rotations and the conventions of MODEL.md §2 — stated once, here.
//
//  * n: local level ENU (x East, y North, z Up); b: body RFU (x Right, y Forward, z Up).
//  * C_a_b maps coordinates in frame a to frame b: v_b = C_a_b * v_a; C_b_a = C_a_b^T.
//  * Quaternions are Hamilton, scalar first (Eigen's convention); q_a_b rotates a-frame
//    coordinates into b, i.e. q_a_b.toRotationMatrix() == C_a_b.
//  * R_x, R_y, R_z are active right-handed rotations about the named axis.
//  * Euler: heading psi from North towards East, pitch theta nose up, roll gamma right
//    side down; C_b_n = R_z(-psi) R_x(theta) R_y(gamma).
//  * Angles in rad, rates in rad/s.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace twinspin {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

/// Euler angles of MODEL.md §2, rad.
struct Euler {
  double heading = 0.0;
  double pitch = 0.0;
  double roll = 0.0;
};

/// [[w]]: skew matrix with skew(w) * v == w.cross(v).
inline Mat3 skew(const Vec3& w) {
  Mat3 m;
  m << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return m;
}

/// Active right-handed rotations about x, y, z (MODEL.md §2).
Mat3 R_x(double angle);
Mat3 R_y(double angle);
Mat3 R_z(double angle);

/// C_b_n = R_z(-heading) R_x(pitch) R_y(roll)   (MODEL.md §2).
Mat3 C_b_n_from_euler(const Euler& e);
/// Inverse of C_b_n_from_euler; heading in (-pi, pi]. At pitch = ±90° heading and roll
/// are not separable; the split then puts the whole angle into heading (roll = 0).
Euler euler_from_C_b_n(const Mat3& C_b_n);
Quat q_b_n_from_euler(const Euler& e);
Euler euler_from_q_b_n(const Quat& q_b_n);

/// Quaternion of the rotation vector rv (|rv| = angle, rad): exact exponential map.
Quat quat_from_rotvec(const Vec3& rv);
/// Rotation vector of a unit quaternion (the shorter of the two equivalent rotations).
Vec3 rotvec_from_quat(const Quat& q);

/// Wrap an angle into (-pi, pi].
double wrap_pi(double angle);

// ---- Platform kinematics, MODEL.md §3 -------------------------------------------------

/// C_b_pA(phiA) = [cos 0 -sin; 0 1 0; sin 0 cos]: table A turns about y_b.
Mat3 C_b_pA(double phi_a);
/// d C_b_pA / d phiA.
Mat3 dC_b_pA(double phi_a);
/// C~_b_pB(phiB) = [1 0 0; 0 cos sin; 0 -sin cos]: table B turns about x_b.
Mat3 C_b_pB_tilde(double phi_b);
/// d C~_b_pB / d phiB.
Mat3 dC_b_pB_tilde(double phi_b);
/// C_delta: the exact rotation by the assembly angle delta about z_b, R_z(delta)^T
/// (MODEL.md §3: the first-order form [1 d 0; -d 1 0; 0 0 1] is not orthogonal).
Mat3 C_delta(double delta);
/// C_b_pB = C~_b_pB(phiB) * C_delta(delta).
Mat3 C_b_pB(double phi_b, double delta);

}  // namespace twinspin
