// The gyro bias temperature model (temperature_calibration.h, EstimatorOptions::
// gyro_temp_coeff_*): the regression recovers a slope; the estimator removes the model
// from the readings and reports the whole bias.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "fusion/temperature_calibration.h"
#include "fusion/twin_estimator.h"

namespace twinspin {
namespace {

TEST(TemperatureRegression, RecoversTheSlopePerAxisAndRefusesASmallSpan) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n(0.0, 1e-5);
  TemperatureRegression reg(25.0);
  const Vec3 k(2e-5, -1e-5, 3e-6), c(1e-3, 2e-3, -4e-4);
  for (int i = 0; i < 2000; ++i) {
    const double T = 20.0 + 0.01 * i;  // 20 degC span
    reg.add(T, c + k * (T - 25.0) + Vec3(n(rng), n(rng), n(rng)));
  }
  reg.add(std::nan(""), Vec3::Ones());  // ignored
  const TemperatureFit f = reg.solve();
  ASSERT_TRUE(f.ok);
  EXPECT_NEAR(f.temp_span, 19.99, 1e-9);
  for (int i = 0; i < 3; ++i) {
    // sigma_k = noise / (sqrt(n) std(T)) = 1e-5 / (44.7 * 5.77 degC) = 3.9e-8: within 4 sigma
    EXPECT_NEAR(f.k(i), k(i), 1.6e-7) << i;
    EXPECT_NEAR(f.offset(i), c(i), 1e-6) << i;
  }
  TemperatureRegression narrow;
  for (int i = 0; i < 100; ++i) narrow.add(25.0 + 0.01 * i, Vec3::Zero());
  EXPECT_FALSE(narrow.solve().ok);
}

TEST(TemperatureModel, EstimatorRemovesTheModelFromReadingsAndReportsTheWholeBias) {
  // GIVEN two estimators, one with a temperature model k on IMU A, fed the same still
  // samples except that the first's gyro A carries k (T - T_ref) on top
  EstimatorOptions with;
  with.gyro_temp_coeff_a = Vec3(1e-5, 0.0, -2e-5);
  TwinEstimator a(with), b{EstimatorOptions{}};
  Estimate ea, eb;
  for (int k = 1; k <= 3000; ++k) {
    SyncedSample s;
    s.t = 0.01 * k;
    s.acc_a = s.acc_b = Vec3(0.0, 0.0, 9.81);
    s.enc_a = s.enc_b = 0.0;
    s.temp_a = s.temp_b = 30.0;
    SyncedSample sa = s;
    sa.gyro_a += with.gyro_temp_coeff_a * (30.0 - with.temp_ref);
    ASSERT_TRUE(a.process(sa, ea));
    ASSERT_TRUE(b.process(s, eb));
  }
  // THEN the filters saw the same readings, and the first reports the model's part on top
  const Vec3 d = ea.x.segment<3>(state::kEpsA) - eb.x.segment<3>(state::kEpsA);
  EXPECT_LT((d - with.gyro_temp_coeff_a * 5.0).norm(), 1e-12);
  // (equal to rounding: the model's removal k (T - T_ref) and the test's addition round
  // differently where the compiler fuses them into one multiply-add, -march=native; a
  // model not removed would differ by ~1e-3 rad after 30 s)
  EXPECT_NEAR(ea.euler.pitch, eb.euler.pitch, 1e-15);
}

}  // namespace
}  // namespace twinspin
