// The stillness detector (stillness_detector.h) on the simulator's body-frame truth plus
// Table 1 noise: still through the paper scenario's still part, moving in its motion.
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "fusion/earth.h"
#include "fusion/error_filter_options.h"
#include "fusion/stillness_detector.h"
#include "sensors/sim/rig_simulator.h"

namespace twinspin {
namespace {

TEST(StillnessDetector, StillPartIsStillAndMotionIsNot) {
  // GIVEN the paper scenario: 60 s still, then the 15 deg sines and the drive
  sim::SimOptions so;
  so.duration = 120.0;
  so.profile.still_duration = 60.0;
  sim::RigSimulator rig(so);
  StillnessDetector det;
  std::mt19937_64 rng(4);
  std::normal_distribution<double> n(0.0, 1.0);
  const double g = earth::normal_gravity(so.lat, so.height);
  SyncedSample s;
  TruthRow t;
  sim::TruthRates rates;
  int still_in_still = 0, still_in_motion = 0, checked_still = 0, checked_motion = 0;
  while (rig.next(s, t, rates)) {
    const double dt = 0.01;
    const Vec3 w = rates.omega_ib_b_mean + 0.033 * kDeg * Vec3(n(rng), n(rng), n(rng));
    const Vec3 f = rates.f_ib_b_mean + 0.056 * Vec3(n(rng), n(rng), n(rng));
    const Stillness st = det.add(dt, w, f, g);
    if (s.t > 3.0 && s.t < 60.0) {
      ++checked_still;
      still_in_still += st.still ? 1 : 0;
    }
    if (s.t > 65.0) {
      ++checked_motion;
      still_in_motion += st.still ? 1 : 0;
    }
  }
  // THEN every window of the still part is still and no window of the motion is
  EXPECT_EQ(still_in_still, checked_still);
  EXPECT_EQ(still_in_motion, 0);
  EXPECT_GT(checked_motion, 5000);
}

/// A detector fed rate and force plus Table 1 noise (0.033 deg/s, 0.056 m/s^2 per sample).
struct NoisyDetector {
  explicit NoisyDetector(unsigned seed) : rng(seed) {}
  Stillness operator()(const Vec3& w, const Vec3& f, double dt) {
    return det.add(dt, w + 0.033 * kDeg * Vec3(n(rng), n(rng), n(rng)), f + 0.056 * Vec3(n(rng), n(rng), n(rng)), 9.81);
  }
  StillnessDetector det;
  std::mt19937_64 rng;
  std::normal_distribution<double> n{0.0, 1.0};
};

TEST(StillnessDetector, ASmallTurnOrAKnockIsMotion) {
  NoisyDetector noisy(5);
  const Vec3 f_still(0.0, 0.0, 9.81);
  Stillness st;
  for (int k = 0; k < 300; ++k) st = noisy(Vec3::Zero(), f_still, 0.01);
  ASSERT_TRUE(st.still);
  // a slow 0.2 deg/s turn
  for (int k = 0; k < 300; ++k) st = noisy(Vec3(0.0, 0.0, 0.2 * kDeg), f_still, 0.01);
  EXPECT_FALSE(st.still);
  for (int k = 0; k < 300; ++k) st = noisy(Vec3::Zero(), f_still, 0.01);
  ASSERT_TRUE(st.still);
  // a knock: 1 m/s^2 for 50 ms
  for (int k = 0; k < 5; ++k) st = noisy(Vec3::Zero(), f_still + Vec3(1.0, 0.0, 0.0), 0.01);
  EXPECT_FALSE(st.still);
}

TEST(StillnessDetector, ANanSampleEndsTheStillPeriodAndTheNextWindowIsStillAgain) {
  // GIVEN a still vehicle, judged still
  NoisyDetector noisy(6);
  StillnessDetector& det = noisy.det;
  const Vec3 f_still(0.0, 0.0, 9.81);
  Stillness st;
  for (int k = 0; k < 300; ++k) st = noisy(Vec3::Zero(), f_still, 0.01);
  ASSERT_TRUE(st.still);
  // WHEN one sample carries a NaN rate, another an infinite force, another no interval
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (const Stillness& bad :
       {det.add(0.01, Vec3(nan, 0.0, 0.0), f_still, 9.81), det.add(0.01, Vec3::Zero(), Vec3(0.0, inf, 9.81), 9.81),
        det.add(nan, Vec3::Zero(), f_still, 9.81), det.add(0.0, Vec3::Zero(), f_still, 9.81)}) {
    // THEN each is not still, and its verdict holds no NaN
    EXPECT_FALSE(bad.still);
    EXPECT_FALSE(bad.window_full);
    EXPECT_TRUE(std::isfinite(bad.rate_rms) && std::isfinite(bad.force_std) && std::isfinite(bad.gravity_error));
  }
  // AND a full window of good samples later the vehicle is still again, with finite sums
  for (int k = 0; k < 199; ++k) st = noisy(Vec3::Zero(), f_still, 0.01);
  EXPECT_FALSE(st.window_full) << "the window restarted at the bad sample";
  for (int k = 0; k < 101; ++k) st = noisy(Vec3::Zero(), f_still, 0.01);
  EXPECT_TRUE(st.still);
  EXPECT_TRUE(std::isfinite(st.rate_rms) && std::isfinite(st.force_std) && std::isfinite(st.gravity_error));
}

}  // namespace
}  // namespace twinspin
