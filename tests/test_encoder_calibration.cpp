// Encoder calibration (MODEL.md §9, encoder_calibration.h): the harmonic error of both
// simulated encoders is recovered from a run with the tables turning at a constant rate
// and the vehicle still; the correction table removes it; bad runs are refused.
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "fusion/encoder_calibration.h"
#include "fusion/error_filter_options.h"
#include "sensors/sim/rig_simulator.h"

namespace twinspin {
namespace {

// A +-0.3 deg systematic error (MODEL.md §9: the thesis' encoders before calibration).
std::vector<EncoderHarmonic> harmonics_a() {
  return {{1, 0.20 * kDeg, -0.05 * kDeg}, {2, -0.06 * kDeg, 0.04 * kDeg}, {3, 0.02 * kDeg, 0.0}};
}
std::vector<EncoderHarmonic> harmonics_b() { return {{1, -0.10 * kDeg, 0.18 * kDeg}, {2, 0.0, -0.05 * kDeg}}; }

// Largest |dphi0_true - dphi0_est| over a full turn, rad.
double worst_residual(const std::vector<EncoderHarmonic>& truth, const std::vector<EncoderHarmonic>& est) {
  double worst = 0.0;
  for (int i = 0; i < 3600; ++i) {
    const double phi = 2.0 * std::numbers::pi * i / 3600.0;
    worst = std::max(worst, std::abs(encoder_systematic_error(truth, phi) - encoder_systematic_error(est, phi)));
  }
  return worst;
}

struct Calibrated {
  EncoderCalibrationResult a, b;
};

Calibrated calibrate(double duration, double rate_dps, std::uint64_t seed) {
  sim::SimOptions so;
  so.seed = seed;
  so.duration = duration;
  so.profile.kind = sim::ProfileKind::kStill;
  so.profile.still_duration = duration;
  so.table_a = motor::ModulationLaw{motor::ModulationLaw::Kind::kConstantRate};
  so.table_a.rate = rate_dps * kDeg;
  so.table_b = so.table_a;
  so.encoder_harmonics_a = harmonics_a();
  so.encoder_harmonics_b = harmonics_b();
  sim::RigSimulator rig(so);
  EncoderCalibrationOptions co;
  co.duration = duration;
  EncoderCalibrator cal_a(co), cal_b(co);
  SyncedSample s;
  TruthRow t;
  while (rig.next(s, t)) {
    // Table A turns about its y axis, table B about its x axis (MODEL.md §1).
    EXPECT_TRUE(cal_a.add(s.t, s.gyro_a.y(), s.enc_a));
    EXPECT_TRUE(cal_b.add(s.t, s.gyro_b.x(), s.enc_b));
  }
  return {cal_a.solve(), cal_b.solve()};
}

TEST(EncoderCalibration, RecoversTheSimulatedHarmonicsOfBothEncoders) {
  // GIVEN 10 min still with both tables at 36 deg/s, Table 1 sensor errors and drift, a
  // +-0.3 deg harmonic error on each encoder, noise 0.036 deg and 0.036 deg counts
  const Calibrated c = calibrate(600.0, 36.0, 3);
  ASSERT_TRUE(c.a.ok) << c.a.reason;
  ASSERT_TRUE(c.b.ok) << c.b.reason;
  // THEN the systematic error left after the correction is within the thesis' 0.036 deg
  // (MODEL.md §9) everywhere on the turn, for both encoders
  const double ra = worst_residual(harmonics_a(), c.a.harmonics);
  const double rb = worst_residual(harmonics_b(), c.b.harmonics);
  std::printf("worst residual systematic error: A %.4f deg, B %.4f deg; fit residual RMS %.4f / %.4f deg\n", ra / kDeg,
              rb / kDeg, c.a.residual_rms / kDeg, c.b.residual_rms / kDeg);
  EXPECT_LT(ra, 0.036 * kDeg);
  EXPECT_LT(rb, 0.036 * kDeg);
  // and the fit's residual is of the order of the encoder's white noise and quantisation
  // (plus the integrated gyro noise the trend does not follow: 0.0033 deg/s/sqrt(Hz) over
  // 10 min), far below the 0.2 deg RMS of the systematic error it removed
  const double noise = std::hypot(0.036, 0.036 / std::sqrt(12.0)) * kDeg;
  for (const EncoderCalibrationResult* r : {&c.a, &c.b}) {
    EXPECT_GT(r->residual_rms, 0.95 * noise);
    EXPECT_LT(r->residual_rms, 2.0 * noise);
  }
  // and the correction table removes the error from a reading
  const EncoderCorrection corr(c.a.harmonics);
  const double phi = 1.234;
  const double reading = phi + encoder_systematic_error(harmonics_a(), phi);
  EXPECT_LT(std::abs(corr.correct(reading) - phi), 0.036 * kDeg);
}

TEST(EncoderCalibration, RefusesARunWithTooFewTurnsOrBadSamples) {
  EncoderCalibrationOptions co;
  co.duration = 10.0;
  EncoderCalibrator cal(co);
  for (int k = 0; k <= 1000; ++k) cal.add(0.01 * k, 0.1, 0.001 * k);  // 0.16 of a turn
  const EncoderCalibrationResult r = cal.solve();
  EXPECT_FALSE(r.ok);
  EXPECT_STREQ(r.reason, "the table turned too little");
  EXPECT_FALSE(cal.add(5.0, 0.1, 0.0));              // time does not increase
  EXPECT_FALSE(cal.add(20.0, 0.1, 0.0));             // beyond the run's duration
  EXPECT_FALSE(cal.add(10.005, std::nan(""), 0.0));  // not finite
  EXPECT_THROW(EncoderCalibrator(EncoderCalibrationOptions{.harmonics = 0}), std::invalid_argument);
}

TEST(EncoderCorrection, RefusesTooManyHarmonicsAndBadNumbers) {
  EXPECT_THROW(EncoderCorrection(std::vector<EncoderHarmonic>(kMaxEncoderHarmonics + 1)), std::invalid_argument);
  EXPECT_THROW(EncoderCorrection({EncoderHarmonic{0, 1.0, 0.0}}), std::invalid_argument);
  EXPECT_EQ(EncoderCorrection{}.correct(0.5), 0.5);
}

}  // namespace
}  // namespace twinspin
