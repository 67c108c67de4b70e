#include "fusion/earth_rate_update.h"

#include <Eigen/Cholesky>

#include "fusion/earth.h"
#include "fusion/error_filter.h"
#include "fusion/truth_model.h"

namespace twinspin {

using namespace state;

RateReadings still_readings(const FilterVec& x, double phi_a, double phi_b, const Eigen::Vector2d& phi_rate,
                            const Mat3& C_b_n, double lat, double gravity, const RateReadings& j) {
  const Vec3 omega = C_b_n.transpose() * earth::omega_ie_n(lat);
  const Vec3 f_b = C_b_n.transpose() * Vec3(0.0, 0.0, gravity);
  const Mat3 C_A = Eigen::Map<const Mat3>(x.data() + kCA);
  const Mat3 C_B = Eigen::Map<const Mat3>(x.data() + kCB);
  const Mat3 M_A = forward_from_filter_C(C_A), M_B = forward_from_filter_C(C_B);
  RateReadings r = j;
  r.accel_a_f = accel_a_reading(f_b, phi_a, Vec3::Zero());
  r.accel_b_f = accel_b_reading(f_b, phi_b, x(kDelta), Vec3::Zero());
  r.gyro_a_f = gyro_a_reading(omega, phi_a, phi_rate(0), M_A, x.segment<3>(kEpsA));
  r.gyro_b_f = gyro_b_reading(omega, phi_b, phi_rate(1), x(kDelta), M_B, x.segment<3>(kEpsB));
  // MODEL.md §11: J_kappa += G_t f_kappa with the truth model's G_t = M G of the filter's G,
  // and IMU B's reading tau later; without them the rows' C (J_f - eps) terms would leave
  // C G_t f in the residual (1e-3 deg/s at the priors, more than the noise of a minute's
  // mean), which the update took for a rate error.
  const StateVec xm = x.head<kN>();
  const GSensitivityRates g = g_sensitivity_rates(xm, phi_a, phi_b, r);
  r.gyro_a_f += M_A * g.a;
  r.gyro_b_f += M_B * g.b + x(kTau) * j.gyro_b_dot_f;
  return r;
}

Vec3 earth_rate_residual(const FilterVec& x, double phi_a, double phi_b, const RateReadings& j, const Mat3& C_b_n,
                         double lat, RateSource src) {
  const Vec3 w_ie = earth::omega_ie_n(lat);
  const Mat3 C_n_b = C_b_n.transpose();
  const Vec3 psi = x.segment<3>(kPsi);
  return body_rate(x.head<kN>(), phi_a, phi_b, j, src) - C_n_b * w_ie + C_n_b * skew(w_ie) * psi;
}

EarthRateMeasurement earth_rate_measurement(const FilterVec& x, double phi_a, double phi_b, const RateReadings& j,
                                            const Mat3& C_b_n, double lat, double dt, const ErrorFilterOptions& o) {
  Mat3xN dw_dx;
  Mat3x6 dw_dv;
  const Vec3 omega = body_rate_jacobian(x.head<kN>(), phi_a, phi_b, j, o.rate_source, dw_dx, dw_dv);
  const Vec3 w_ie = earth::omega_ie_n(lat);
  const Mat3 C_n_b = C_b_n.transpose();
  const Mat3 H_psi = C_n_b * skew(w_ie);
  EarthRateMeasurement m;
  m.residual = omega - C_n_b * w_ie + H_psi * x.segment<3>(kPsi);
  Eigen::Matrix<double, 3, kNF>& H = m.H_raw;
  H.setZero();
  H.leftCols<Mat3xN::ColsAtCompileTime>() = dw_dx;
  H.middleCols<3>(kPsi) = H_psi;
  // Whitening: R = D R_v D^T = L L^T; L^-1 [H | nu] have unit, independent noise.
  const Mat3 R = dw_dv * gyro_noise_variance(o, dt).asDiagonal() * dw_dv.transpose();
  const Eigen::LLT<Mat3> llt(R);
  const auto L = llt.matrixL();
  m.L = L;
  const Eigen::Matrix<double, 3, kNF> Hw = L.solve(H);
  const Vec3 nu = L.solve(Vec3(-m.residual));
  for (int i = 0; i < 3; ++i) m.H[i] = Hw.row(i);
  m.innovation = nu;
  return m;
}

}  // namespace twinspin
