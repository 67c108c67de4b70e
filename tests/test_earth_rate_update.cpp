// The Earth-rate update while still (fusion/earth_rate_update.h): its rows against central
// differences of the measurement function, its whitening, and a rate error common to both
// IMUs in body axes — which the gyro difference cannot see — found on a still vehicle.
#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "fusion/earth.h"
#include "fusion/earth_rate_update.h"
#include "fusion/error_filter.h"
#include "fusion/twin_estimator.h"
#include "sensors/sim/rig_simulator.h"
#include "sensors/truth_state.h"
#include "tests/support/estimator_pair.h"

namespace twinspin {
namespace {

using namespace state;

TEST(EarthRateUpdate, RowsAreTheDerivativeOfTheMeasurement) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01;
  for (int trial = 0; trial < 5; ++trial) {
    // GIVEN error states, attitude errors, readings of a still vehicle and an attitude
    FilterVec x = FilterVec::Zero();
    for (int k = kErr; k < kN; ++k) x(k) = 0.01 * n01(rng);
    for (int k = 0; k < 3; ++k) x(kPsi + k) = 0.01 * n01(rng);
    const double phi_a = n01(rng), phi_b = n01(rng);
    RateReadings j;
    j.gyro_a = j.gyro_a_f = Vec3(n01(rng), n01(rng), n01(rng)) * 0.3;
    j.gyro_b = j.gyro_b_f = Vec3(n01(rng), n01(rng), n01(rng)) * 0.3;
    const Mat3 C_b_n = C_b_n_from_euler(Euler{n01(rng), 0.2 * n01(rng), 0.2 * n01(rng)});
    const double lat = 0.9, dt = 0.01;
    ErrorFilterOptions o;
    o.gyro_noise_density_b = Vec3(0.002, 0.004, 0.003) * kDeg;  // per-axis noise: R is not diagonal
    const EarthRateMeasurement m = earth_rate_measurement(x, phi_a, phi_b, j, C_b_n, lat, dt, o);
    // WHEN h(x) is differentiated numerically in every state (the table angles: in the
    // angles of the interval's middle the rows are evaluated at)
    const double h = 1e-6;
    for (int k = 0; k < kNF; ++k) {
      FilterVec up = x, dn = x;
      up(k) += h;
      dn(k) -= h;
      const double da = k == kPhiA ? h : 0.0, db = k == kPhiB ? h : 0.0;
      const Vec3 d = (earth_rate_residual(up, phi_a + da, phi_b + db, j, C_b_n, lat, o.rate_source) -
                      earth_rate_residual(dn, phi_a - da, phi_b - db, j, C_b_n, lat, o.rate_source)) /
                     (2.0 * h);
      // THEN the analytic rows agree (h(x) is linear in psi; the rest is the rate model)
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(m.H_raw(i, k), d(i), 1e-7) << trial << " " << i << " " << k;
    }
    // and the whitened rows and innovations are L^-1 of the raw ones, R = L L^T = D R_v D^T
    EXPECT_LT((m.residual - earth_rate_residual(x, phi_a, phi_b, j, C_b_n, lat, o.rate_source)).norm(), 1e-15);
    EXPECT_LT((m.L * m.innovation + m.residual).norm(), 1e-12 * m.residual.norm() + 1e-18);
    for (int i = 0; i < 3; ++i) {
      Eigen::Matrix<double, 1, kNF> back = Eigen::Matrix<double, 1, kNF>::Zero();
      for (int c = 0; c < 3; ++c) back += m.L(i, c) * m.H[c];
      EXPECT_LT((back - m.H_raw.row(i)).norm(), 1e-12 * m.H_raw.norm());
    }
    Mat3xN dw_dx;
    Mat3x6 dw_dv;
    body_rate_jacobian(x.head<kN>(), phi_a, phi_b, j, o.rate_source, dw_dx, dw_dv);
    const Mat3 R = dw_dv * gyro_noise_variance(o, dt).asDiagonal() * dw_dv.transpose();
    EXPECT_LT((m.L * m.L.transpose() - R).norm(), 1e-12 * R.norm());
  }
}

// A still vehicle with the tables stopped at 0 and the same gyro bias in both IMUs (their
// sensor axes are then the body axes): the gyro difference sees nothing of it.
sim::SimOptions common_bias_run() {
  sim::SimOptions so;
  so.seed = 5;
  so.duration = 900.0;
  so.theta = 0.0;
  so.profile.kind = sim::ProfileKind::kStill;
  so.table_a.kind = so.table_b.kind = motor::ModulationLaw::Kind::kStopped;
  sim::ImuErrors ea, eb;
  ea.gyro_bias0 = eb.gyro_bias0 = Vec3(0.003, -0.005, 0.01) * kDeg;
  ea.accel_bias = Vec3(0.02, -0.03, 0.01);
  eb.accel_bias = Vec3(-0.01, 0.02, 0.03);
  so.imu_a_errors = ea;
  so.imu_b_errors = eb;
  so.delta = 0.0;
  return so;
}

TEST(EarthRateUpdate, FindsARateErrorCommonToBothImus) {
  // GIVEN the estimator with and without the Earth-rate update (the tilt update off in
  // both, so that only the rate reference differs), with the thesis' 27 states: with the
  // tables stopped the specific force is constant and a common vertical bias and the
  // isotropic g-sensitivity k g are the same rate error (both estimators would hold the
  // heading alike, splitting it; the isotropic case: FilterRigErrors.Isotropic...)
  EstimatorOptions with, without;
  with.filter.rig_errors = without.filter.rig_errors = false;
  with.gravity.enabled = without.gravity.enabled = false;
  without.earth_rate.enabled = false;
  TwinEstimator a(with), b(without);
  TruthRow t;
  Estimate ea, eb;
  // WHEN both run for 900 s still
  testing::run_pair(common_bias_run(), a, b, ea, eb, t, [](auto&&...) {});
  const double head_with = std::abs(wrap_pi(ea.euler.heading - t.euler.heading));
  const double head_without = std::abs(wrap_pi(eb.euler.heading - t.euler.heading));
  // THEN without it the heading drifts with the vertical bias (0.01 deg/s: ~9 deg), with it
  // the heading stays within 0.2 deg and the common bias is estimated
  EXPECT_GT(head_without, 5.0 * kDeg);
  EXPECT_LT(head_with, 0.2 * kDeg);
  const double common_z = 0.5 * (ea.x(kEpsA + 2) + ea.x(kEpsB + 2));
  EXPECT_NEAR(common_z, 0.01 * kDeg, 0.001 * kDeg);
  EXPECT_GT(a.stats().earth_rate_used, 200000u);
  EXPECT_LT(a.stats().earth_rate_rejected, a.stats().earth_rate_used / 100);
  // and the tilt stays where the accelerometers put it (the x, y biases are found too)
  EXPECT_LT(std::abs(wrap_pi(ea.euler.pitch - t.euler.pitch)), 0.3 * kDeg);
  EXPECT_LT(std::abs(wrap_pi(ea.euler.roll - t.euler.roll)), 0.3 * kDeg);
}

}  // namespace
}  // namespace twinspin
