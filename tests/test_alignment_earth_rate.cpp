// The Earth-rate update during the alignment (docs/filter.md, "Earth rate while still";
// MODEL.md §11): every filter step of the alignment on a still vehicle makes it, and an
// alignment that lasts as long as the vehicle stays still (ended on command) ends with
// lower bias and heading sigmas than the 10 s levelling, the heading within them.
#include <cmath>

#include <gtest/gtest.h>

#include "fusion/twin_estimator.h"
#include "sensors/sim/rig_simulator.h"
#include "sensors/truth_state.h"

namespace twinspin {
namespace {

using namespace state;

sim::SimOptions still_run(double duration, unsigned seed) {
  sim::SimOptions so;
  so.seed = seed;
  so.duration = duration;
  so.profile.kind = sim::ProfileKind::kStill;
  so.profile.initial = Euler{0.6, 0.01, -0.02};
  return so;
}

TEST(AlignmentEarthRate, EveryStillStepOfTheLevellingMakesTheUpdate) {
  // GIVEN a still start with the tables turning and the alignment ending by itself
  sim::RigSimulator rig(still_run(15.0, 21));
  TwinEstimator est;
  SyncedSample s;
  TruthRow t;
  Estimate e;
  std::uint64_t still_steps = 0, steps_before = 0, at_end = 0;
  bool ended = false;
  while (rig.next(s, t)) {
    // (the filter step a sample makes sees the stillness verdict of the samples before it)
    const bool aligning = est.alignment().aligning, still = est.stillness().still;
    steps_before = est.stats().filter_steps;
    ASSERT_TRUE(est.process(s, e));
    if (aligning && still && est.stats().filter_steps > steps_before) ++still_steps;
    if (!ended && e.mode == Mode::kAutonomous) {
      at_end = est.stats().earth_rate_used + est.stats().earth_rate_rejected;
      ended = true;
    }
  }
  ASSERT_TRUE(ended);
  // WHEN the levelling (10 s) is over: the stillness window (2 s) was full for ~8 s of it
  // THEN every still filter step of the alignment made the three scalar updates, and
  // almost none were gated out
  EXPECT_GT(still_steps, 700u);
  EXPECT_EQ(at_end, 3 * still_steps);
  EXPECT_LT(est.stats().earth_rate_rejected, est.stats().earth_rate_used / 100);
}

// The first estimate after the alignment ended (on command at finish_t, or by itself).
struct AlignmentEnd {
  Estimate e;
  TruthRow truth;
};

AlignmentEnd align(const EstimatorOptions& o, double finish_t) {
  sim::RigSimulator rig(still_run(finish_t + 1.0, 23));
  TwinEstimator est(o);
  SyncedSample s;
  TruthRow t;
  Estimate e;
  AlignmentEnd end;
  bool ended = false;
  while (rig.next(s, t) && !ended) {
    EXPECT_TRUE(est.process(s, e));
    if (e.mode == Mode::kAutonomous) {
      end = AlignmentEnd{e, t};
      ended = true;
    }
    if (!o.alignment.finish_automatically && s.t >= finish_t && est.alignment().aligning) {
      EXPECT_TRUE(est.finish_alignment().finished) << s.t;
    }
  }
  EXPECT_TRUE(ended);
  return end;
}

TEST(AlignmentEarthRate, ALongStillAlignmentEndsWithLowerBiasAndHeadingSigmas) {
  // GIVEN a still vehicle with the tables turning, heading given with sigma 1 deg
  // (the given heading 0.5 deg off the true 0.6 rad)
  EstimatorOptions levelling;  // the alignment ends by itself after the 10 s levelling
  levelling.initial_heading = 0.6 + 0.5 * kDeg;
  EstimatorOptions long_still = levelling;
  long_still.alignment.finish_automatically = false;  // the daemon's alignment.finish: command
  EstimatorOptions long_without = long_still;
  long_without.earth_rate.enabled = false;
  // WHEN the alignment ends after the levelling, or on command after 300 s (with and
  // without the Earth-rate update)
  const AlignmentEnd short_end = align(levelling, 10.0);
  const AlignmentEnd long_end = align(long_still, 300.0);
  const AlignmentEnd long_no_er = align(long_without, 300.0);
  ASSERT_GT(long_end.e.t, 300.0);
  // THEN the long alignment ends with lower sigmas of the vertical biases and of the heading
  // (the east Earth rate gyrocompasses)
  for (int idx : {kEpsA + 2, kEpsB + 2}) {
    EXPECT_LT(long_end.e.sigma(idx), 0.9 * short_end.e.sigma(idx)) << names()[idx];
    EXPECT_LT(long_end.e.sigma(idx), 0.8 * long_no_er.e.sigma(idx))
        << names()[idx];  // 4.9 vs 7.0 deg/h (the bias walk)
  }
  EXPECT_NEAR(long_no_er.e.sigma_euler.heading, long_still.initial_heading_sigma, 1e-6 * kDeg);
  // ... the heading only in the 27-state filter: with the real-rig states (the default) the
  // g-sensitivity states take up what the horizontal Earth rate tells of the heading on a
  // still base (measured: its sigma stays at the given 1.000 deg after 300 s)
  EstimatorOptions thesis_levelling = levelling, thesis_long = long_still;
  thesis_levelling.filter.rig_errors = thesis_long.filter.rig_errors = false;
  const AlignmentEnd thesis_short_end = align(thesis_levelling, 10.0);
  const AlignmentEnd thesis_long_end = align(thesis_long, 300.0);
  EXPECT_LT(thesis_long_end.e.sigma_euler.heading, thesis_short_end.e.sigma_euler.heading - 1e-3 * kDeg);
  // AND what the Earth rate found of the heading is inside its sigma, the tilt too
  const Estimate& e = long_end.e;
  EXPECT_LT(std::abs(wrap_pi(e.euler.heading - long_end.truth.euler.heading)), 3.0 * e.sigma_euler.heading);
  EXPECT_LT(std::abs(wrap_pi(e.euler.pitch - long_end.truth.euler.pitch)), 3.0 * e.sigma_euler.pitch);
  EXPECT_LT(std::abs(wrap_pi(e.euler.roll - long_end.truth.euler.roll)), 3.0 * e.sigma_euler.roll);
}

}  // namespace
}  // namespace twinspin
