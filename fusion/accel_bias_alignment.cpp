#include "fusion/accel_bias_alignment.h"

#include <cmath>

#include <Eigen/Eigenvalues>

#include "fusion/attitude.h"

namespace twinspin {

AccelBiasAlignment::AccelBiasAlignment(double accel_sigma) : accel_var_(accel_sigma * accel_sigma) {}

void AccelBiasAlignment::reset() {
  AtA_.setZero();
  Aty_.setZero();
  n_ = 0;
}

void AccelBiasAlignment::add(double phi_a, double phi_b, double delta, const Vec3& acc_a, const Vec3& acc_b) {
  // Rows for IMU A: [C_b_pA, I, 0]; for IMU B: [C_b_pB, 0, I] (MODEL.md §4).
  Eigen::Matrix<double, 6, 9> A = Eigen::Matrix<double, 6, 9>::Zero();
  A.block<3, 3>(0, 0) = C_b_pA(phi_a);
  A.block<3, 3>(0, 3).setIdentity();
  A.block<3, 3>(3, 0) = C_b_pB(phi_b, delta);
  A.block<3, 3>(3, 6).setIdentity();
  Eigen::Matrix<double, 6, 1> y;
  y << acc_a, acc_b;
  AtA_.noalias() += A.transpose() * A;
  Aty_.noalias() += A.transpose() * y;
  ++n_;
}

AccelAlignment AccelBiasAlignment::solve(double heading) const {
  AccelAlignment r;
  r.samples = n_;
  if (n_ < 10) {
    r.reason = "too few still samples";
    return r;
  }
  // Observability: the smallest eigenvalue of the normal matrix, relative to the largest
  // (n for a well-conditioned fit). A stopped table makes it ~0.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> eig(AtA_);
  if (eig.eigenvalues()(0) < 1e-3 * eig.eigenvalues()(8)) {
    r.reason = "biases not separable from gravity: a table has not turned enough";
    return r;
  }
  const Eigen::Matrix<double, 9, 9> N_inv =
      eig.eigenvectors() * eig.eigenvalues().cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  const Eigen::Matrix<double, 9, 1> x = N_inv * Aty_;
  r.f_ib_b = x.head<3>();
  r.bias_a = x.segment<3>(3);
  r.bias_b = x.tail<3>();
  r.P = accel_var_ * N_inv;
  r.attitude = level_from_accelerometers(r.f_ib_b, heading);
  // Pitch and roll sigma: the tilt components of f_b across it, divided by |f_b|.
  const double g = r.f_ib_b.norm();
  const Mat3 Pf = r.P.topLeftCorner<3, 3>();
  const Vec3 u = r.f_ib_b / g;
  // Pitch (about x_b) tilts f_b towards y_b, roll (about y_b) towards x_b (MODEL.md §2):
  // the components of f_b's error across f_b along those axes, over |f_b|.
  const Vec3 ex = (Vec3::UnitX() - u * u.x()).normalized(), ey = (Vec3::UnitY() - u * u.y()).normalized();
  r.sigma = Euler{0.0, std::sqrt(ey.dot(Pf * ey)) / g, std::sqrt(ex.dot(Pf * ex)) / g};
  r.ok = true;
  return r;
}

}  // namespace twinspin
