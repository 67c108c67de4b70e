#include "fusion/reading_smoother.h"

#include <Eigen/Cholesky>

namespace twinspin {

namespace {

// Accumulates the normal equations of y(tau) = a0 + a1 tau + a2 tau^2 for 3 channels.
struct QuadFit {
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d b = Eigen::Matrix3d::Zero();  // column per channel
  int n = 0;
  void add(double tau, const Vec3& y) {
    const Vec3 phi(1.0, tau, tau * tau);
    N.noalias() += phi * phi.transpose();
    b.noalias() += phi * y.transpose();
    ++n;
  }
  bool solve(Vec3& at_zero) const {
    Eigen::Matrix3d coef;
    if (!coefficients(coef)) return false;
    at_zero = coef.row(0).transpose();
    return at_zero.allFinite();
  }
  // Row i: the coefficient of tau^i for each channel.
  bool coefficients(Eigen::Matrix3d& coef) const {
    if (n < 4) return false;
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(N);
    if (ldlt.info() != Eigen::Success) return false;
    coef = ldlt.solve(b);
    return coef.allFinite();
  }
};

}  // namespace

SmoothedGyro smooth_gyro(const SampleWindow& w, std::size_t first, std::size_t center, std::size_t last) {
  auto midpoint = [&w](std::size_t i) { return i == 0 ? w[i].t : 0.5 * (w[i].t + w[i - 1].t); };
  const double t_c = midpoint(center);
  // Abscissae scaled to the half window so the normal equations stay well conditioned.
  const double scale = std::max(1e-9, 0.5 * (w[last].t - w[first].t));
  QuadFit fa, fb;
  for (std::size_t i = first; i <= last; ++i) {
    if (i == center) continue;
    const double tau = (midpoint(i) - t_c) / scale;
    if (w[i].valid_a) fa.add(tau, w[i].gyro_a);
    if (w[i].valid_b) fb.add(tau, w[i].gyro_b);
  }
  SmoothedGyro out;
  out.ok = fa.solve(out.gyro_a) && fb.solve(out.gyro_b);
  return out;
}

EncoderFit fit_encoders(const SampleWindow& w, std::size_t first, std::size_t last, double t_now, double t_prev) {
  const double scale = std::max(1e-9, 0.5 * (w[last].t - w[first].t));
  QuadFit f;
  // Angles relative to the newest reading keep the fit well conditioned for spinning tables.
  const Vec3 ref(w[last].enc_a, w[last].enc_b, 0.0);
  for (std::size_t i = first; i <= last; ++i) {
    const Vec3 y(w[i].enc_a, w[i].enc_b, 0.0);
    if (y.allFinite()) f.add((w[i].t - t_now) / scale, y - ref);
  }
  EncoderFit out;
  Eigen::Matrix3d c;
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
