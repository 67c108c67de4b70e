// The checks a prior from the state file passes before a filter starts from it
// (fusion/error_prior.h usable(), fusion/encoder_harmonics.h harmonics_in_range()).
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "fusion/encoder_harmonics.h"
#include "fusion/error_prior.h"

namespace twinspin {
namespace {

using namespace state;

ErrorPrior good_prior() {
  ErrorPrior p;
  p.P = StateMat::Identity() * 1e-6;
  p.x(kEpsA) = 0.01;
  p.x(kCB + 4) = 0.002;
  p.theta = 1e-5;
  p.accel_bias_a = Vec3(0.05, -0.02, 0.1);
  return p;
}

std::string why_not(const ErrorPrior& p) {
  const char* why = "";
  return usable(p, &why) ? std::string("usable") : std::string(why);
}

TEST(PriorChecks, ATable1PriorIsUsable) { EXPECT_EQ(why_not(good_prior()), "usable"); }

TEST(PriorChecks, ACovarianceThatIsNotPositiveSemiDefiniteIsRefused) {
  ErrorPrior p = good_prior();
  p.P(kEpsA, kEpsB) = p.P(kEpsB, kEpsA) = 1.5e-6;  // symmetric, positive diagonal, correlation 1.5
  EXPECT_EQ(why_not(p), "covariance not positive semi-definite");
  p.P(kEpsA, kEpsB) = p.P(kEpsB, kEpsA) = 0.999e-6;  // correlation below 1: fine
  EXPECT_EQ(why_not(p), "usable");
  // The table angles are not used: their entries do not count.
  ErrorPrior q = good_prior();
  q.P(kPhiA, kPhiB) = q.P(kPhiB, kPhiA) = 1.0;
  EXPECT_EQ(why_not(q), "usable");
}

TEST(PriorChecks, EstimatesAndSigmasBeyondTheBoundsAreRefused) {
  auto with = [](auto edit) {
    ErrorPrior p = good_prior();
    edit(p);
    return why_not(p);
  };
  EXPECT_EQ(with([](ErrorPrior& p) { p.x(kEpsB + 2) = -1.0; }), "gyro bias or its sigma beyond 0.7 rad/s");
  EXPECT_EQ(with([](ErrorPrior& p) { p.P(kEpsA + 1, kEpsA + 1) = 1.0; }), "gyro bias or its sigma beyond 0.7 rad/s");
  EXPECT_EQ(with([](ErrorPrior& p) { p.x(kCA + 8) = 0.5; }),
            "scale factor or misalignment (C_A, C_B) or its sigma beyond 0.1");
  EXPECT_EQ(with([](ErrorPrior& p) { p.x(kDelta) = 0.3; }), "angle delta or its sigma beyond 0.2 rad");
  EXPECT_EQ(with([](ErrorPrior& p) { p.theta = 0.01; }), "theta or its sigma beyond 1e-3 rad/s^2/sqrt(Hz)");
  EXPECT_EQ(with([](ErrorPrior& p) { p.accel_bias_b.y() = 9.81; }), "accelerometer bias beyond 5 m/s^2");
  // MODEL.md §11: 20 deg/s/g of g-sensitivity, a 0.5 s time offset
  EXPECT_EQ(with([](ErrorPrior& p) { p.x(kGB + 4) = 20.0 * kDeg / 9.80665; }),
            "gyro g-sensitivity (G_A, G_B) or its sigma beyond 10 deg/s/g");
  EXPECT_EQ(with([](ErrorPrior& p) { p.P(kTau, kTau) = 0.25; }), "time offset tau_b or its sigma beyond 0.1 s");
  // At the bounds: still usable.
  EXPECT_EQ(with([](ErrorPrior& p) {
              p.x(kEpsA) = 0.69;
              p.x(kCA) = 0.099;
              p.x(kDelta) = 0.19;
              p.accel_bias_b.x() = -4.9;
              p.x(kGA) = 9.9 * kDeg / 9.80665;
              p.x(kTau) = -0.099;
            }),
            "usable");
}

TEST(PriorChecks, EncoderTablesOutOfRangeAreRefused) {
  const char* why = "";
  EXPECT_TRUE(harmonics_in_range({}, &why));
  EXPECT_TRUE(harmonics_in_range({{1, 0.005, -0.002}, {2, 0.001, 0.0}, {4, 0.0, 0.0005}}, &why)) << why;
  EXPECT_FALSE(harmonics_in_range({{1, 0.03, 0.03}}, &why));  // 2.4 deg
  EXPECT_STREQ(why, "encoder harmonic amplitude beyond 2 deg");
  EXPECT_FALSE(harmonics_in_range({{1, std::numeric_limits<double>::quiet_NaN(), 0.0}}, &why));
  EXPECT_STREQ(why, "encoder harmonic coefficient not finite");
  EXPECT_FALSE(harmonics_in_range({{65, 0.0, 1e-4}}, &why));
  EXPECT_STREQ(why, "encoder harmonic number k outside 1..64");
  EXPECT_FALSE(harmonics_in_range({{0, 1e-4, 0.0}}, &why));
  EXPECT_FALSE(harmonics_in_range({{40, 0.03, 0.0}}, &why));  // 40 x 0.03 > 1: the correction folds over
  EXPECT_STREQ(why, "encoder harmonics: the corrected angle would not increase with the reading");
}

}  // namespace
}  // namespace twinspin
