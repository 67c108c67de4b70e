#include "fusion/accel_bias_alignment.h"

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "fusion/attitude.h"

namespace twinspin {

namespace {

using Mat10 = Eigen::Matrix<double, AccelAlignment::kN, AccelAlignment::kN>;
using Vec10 = Eigen::Matrix<double, AccelAlignment::kN, 1>;
using Mat6x10 = Eigen::Matrix<double, 6, AccelAlignment::kN>;

// Normal-equation rows of one IMU, y = C v + da: [C, I]^T [C, I] and [C, I]^T y.
void accumulate(const Mat3& C, const Vec3& y, Eigen::Matrix<double, 6, 6>& N, Eigen::Matrix<double, 6, 1>& b) {
  N.topLeftCorner<3, 3>() += Mat3::Identity();  // C^T C, C a rotation
  N.topRightCorner<3, 3>() += C.transpose();
  N.bottomLeftCorner<3, 3>() += C;
  N.bottomRightCorner<3, 3>() += Mat3::Identity();
  b.head<3>().noalias() += C.transpose() * y;
  b.tail<3>() += y;
}

}  // namespace

AccelBiasAlignment::AccelBiasAlignment(double accel_sigma, double delta_sigma)
    : accel_var_(accel_sigma * accel_sigma), delta_sigma_(delta_sigma) {}

void AccelBiasAlignment::reset() {
  N_a_.setZero();
  N_b_.setZero();
  b_a_.setZero();
  b_b_.setZero();
  delta_newest_ = 0.0;
  n_ = 0;
}

void AccelBiasAlignment::add(double phi_a, double phi_b, double delta, const Vec3& acc_a, const Vec3& acc_b) {
  // MODEL.md §4: f_A = C_b_pA f_b + da_A; f_B = C~_b_pB (C_delta f_b) + da_B.
  accumulate(C_b_pA(phi_a), acc_a, N_a_, b_a_);
  accumulate(C_b_pB_tilde(phi_b), acc_b, N_b_, b_b_);
  delta_newest_ = delta;
  ++n_;
}

AccelAlignment AccelBiasAlignment::solve(double heading) const { return solve(heading, delta_newest_, delta_sigma_); }

AccelAlignment AccelBiasAlignment::solve(double heading, double delta_prior, double delta_sigma) const {
  using R = AccelAlignment;
  AccelAlignment r;
  r.samples = n_;
  if (n_ < 10) {
    r.reason = "too few still samples";
    return r;
  }
  // The unknowns x = [f_b, da_A, da_B, delta]; IMU A sees [v, da] = S_A x with v = f_b,
  // IMU B sees [C_delta(delta) f_b, da_B], linearised about the current delta:
  // d(C_delta f_b)/d delta = C_delta (-[[z]]) f_b (C_delta = R_z(delta)^T, frames.h).
  Mat6x10 S_a = Mat6x10::Zero();
  S_a.block<3, 3>(0, R::kF).setIdentity();
  S_a.block<3, 3>(3, R::kBiasA).setIdentity();
  const double delta_info = delta_sigma > 0.0 ? 1.0 / (delta_sigma * delta_sigma) : 0.0;
  Vec10 x = Vec10::Zero();
  x(R::kDelta) = delta_prior;
  Mat10 H;
  for (int it = 0; it < 8; ++it) {
    const Mat3 Cd = C_delta(x(R::kDelta));
    Mat6x10 S_b = Mat6x10::Zero();
    S_b.block<3, 3>(0, R::kF) = Cd;
    S_b.block<3, 1>(0, R::kDelta) = -Cd * Vec3::UnitZ().cross(x.segment<3>(R::kF));
    S_b.block<3, 3>(3, R::kBiasB).setIdentity();
    Vec6 theta_b;
    theta_b << Cd * x.segment<3>(R::kF), x.segment<3>(R::kBiasB);
    // Gauss-Newton on the sum of squares (1/sigma_a^2 scaled out) plus the delta prior.
    H.noalias() = S_a.transpose() * N_a_ * S_a + S_b.transpose() * N_b_ * S_b;
    Vec10 g = S_a.transpose() * (N_a_ * (S_a * x) - b_a_) + S_b.transpose() * (N_b_ * theta_b - b_b_);
    if (it == 0) {
      // Observability of [f_b, da_A, da_B] (delta held): the smallest eigenvalue of their
      // normal matrix relative to the largest (n for a well-conditioned fit). A stopped
      // table makes it ~0.
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> eig(H.topLeftCorner<9, 9>());
      if (eig.eigenvalues()(0) < 1e-3 * eig.eigenvalues()(8)) {
        r.reason = "biases not separable from gravity: a table has not turned enough";
        return r;
      }
    }
    if (delta_info > 0.0) {
      H(R::kDelta, R::kDelta) += accel_var_ * delta_info;
      g(R::kDelta) += accel_var_ * delta_info * (x(R::kDelta) - delta_prior);
    } else {  // delta known: held at its prior
      H.row(R::kDelta).setZero();
      H.col(R::kDelta).setZero();
      H(R::kDelta, R::kDelta) = 1.0;
      g(R::kDelta) = 0.0;
    }
    const Vec10 dx = -H.ldlt().solve(g);
    x += dx;
    if (dx.head<9>().cwiseAbs().maxCoeff() < 1e-12 && std::abs(dx(R::kDelta)) < 1e-12) break;
  }
  r.f_ib_b = x.segment<3>(R::kF);
  r.bias_a = x.segment<3>(R::kBiasA);
  r.bias_b = x.segment<3>(R::kBiasB);
  r.delta = x(R::kDelta);
  r.P = accel_var_ * H.inverse();
  if (!(delta_info > 0.0)) {
    r.P.row(R::kDelta).setZero();
    r.P.col(R::kDelta).setZero();
  }
  r.attitude = level_from_accelerometers(r.f_ib_b, heading);
  // Pitch and roll sigma: the tilt components of f_b across it, divided by |f_b|.
  const double g = r.f_ib_b.norm();
  const Mat3 Pf = r.P.block<3, 3>(R::kF, R::kF);
  const Vec3 u = r.f_ib_b / g;
  // Pitch (about x_b) tilts f_b towards y_b, roll (about y_b) towards x_b (MODEL.md §2):
  // the components of f_b's error across f_b along those axes, over |f_b|.
  const Vec3 ex = (Vec3::UnitX() - u * u.x()).normalized(), ey = (Vec3::UnitY() - u * u.y()).normalized();
  r.sigma = Euler{0.0, std::sqrt(ey.dot(Pf * ey)) / g, std::sqrt(ex.dot(Pf * ex)) / g};
  r.ok = true;
  return r;
}

}  // namespace twinspin
