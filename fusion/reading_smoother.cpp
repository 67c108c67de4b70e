#include "fusion/reading_smoother.h"

#include <Eigen/Cholesky>

namespace twinspin {

namespace {

// Accumulates the normal equations of y(tau) = a0 + a1 tau + a2 tau^2 for C channels.
template <int C>
struct QuadFit {
  using Channels = Eigen::Matrix<double, C, 1>;
  using Coefficients = Eigen::Matrix<double, 3, C>;
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
  Coefficients b = Coefficients::Zero();  // column per channel
  int n = 0;
  void add(double tau, const Channels& y) {
    const Vec3 phi(1.0, tau, tau * tau);
    N.noalias() += phi * phi.transpose();
    b.noalias() += phi * y.transpose();
    ++n;
  }
  // Row i: the coefficient of tau^i for each channel.
  bool coefficients(Coefficients& coef) const {
    if (n < 4) return false;
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(N);
    if (ldlt.info() != Eigen::Success) return false;
    coef = ldlt.solve(b);
    return coef.allFinite();
  }
};

// One IMU's gyro and accelerometer channels.
using ImuFit = QuadFit<6>;
Eigen::Matrix<double, 6, 1> imu_channels(const Vec3& gyro, const Vec3& acc) {
  Eigen::Matrix<double, 6, 1> y;
  y << gyro, acc;
  return y;
}

}  // namespace

SmoothedGyro smooth_gyro(const SampleWindow& w, std::size_t first, std::size_t center, std::size_t last) {
  auto midpoint = [&w](std::size_t i) { return i == 0 ? w[i].t : 0.5 * (w[i].t + w[i - 1].t); };
  const double t_c = midpoint(center);
  // Abscissae scaled to the half window so the normal equations stay well conditioned.
  const double scale = std::max(1e-9, 0.5 * (w[last].t - w[first].t));
  ImuFit fa, fb;
  for (std::size_t i = first; i <= last; ++i) {
    if (i == center) continue;
    const double tau = (midpoint(i) - t_c) / scale;
    if (w[i].valid_a) fa.add(tau, imu_channels(w[i].gyro_a, w[i].acc_a));
    if (w[i].valid_b) fb.add(tau, imu_channels(w[i].gyro_b, w[i].acc_b));
  }
  SmoothedGyro out;
  ImuFit::Coefficients ca, cb;
  out.ok = fa.coefficients(ca) && fb.coefficients(cb);
  if (!out.ok) return out;
  out.gyro_a = ca.block<1, 3>(0, 0).transpose();
  out.acc_a = ca.block<1, 3>(0, 3).transpose();
  out.gyro_b = cb.block<1, 3>(0, 0).transpose();
  out.acc_b = cb.block<1, 3>(0, 3).transpose();
  out.gyro_b_dot = cb.block<1, 3>(1, 0).transpose() / scale;  // d/dt = d/dtau / scale
  return out;
}

EncoderFit fit_encoders(const SampleWindow& w, std::size_t first, std::size_t last, double t_now, double t_prev) {
  const double scale = std::max(1e-9, 0.5 * (w[last].t - w[first].t));
  QuadFit<3> f;
  // Angles relative to the newest reading keep the fit well conditioned for spinning tables.
  const Vec3 ref(w[last].enc_a, w[last].enc_b, 0.0);
  for (std::size_t i = first; i <= last; ++i) {
    const Vec3 y(w[i].enc_a, w[i].enc_b, 0.0);
    if (y.allFinite()) f.add((w[i].t - t_now) / scale, y - ref);
  }
  EncoderFit out;
  QuadFit<3>::Coefficients c;
  if (!f.coefficients(c)) return out;
  const double tau = (t_prev - t_now) / scale;
  const Vec3 now = c.row(0).transpose();
  const Vec3 prev = (c.row(0) + tau * c.row(1) + tau * tau * c.row(2)).transpose();
  out.now = (now + ref).head<2>();
  out.prev = (prev + ref).head<2>();
  out.ok = true;
  return out;
}

}  // namespace twinspin
