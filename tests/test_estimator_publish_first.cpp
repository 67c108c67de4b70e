// TwinEstimator's two halves (twin_estimator.h, "Publish first"): integrate() + update()
// give exactly what process() gives, and the early attitude integrate() gives before the
// filter step is the final one's up to that step's correction.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "fusion/twin_estimator.h"
#include "sensors/sim/rig_simulator.h"
#include "tests/support/attitude_error.h"

namespace twinspin {
namespace {

void expect_same(const Estimate& a, const Estimate& b, std::size_t k) {
  EXPECT_EQ(a.t, b.t) << "sample " << k;
  EXPECT_EQ(a.mode, b.mode) << "sample " << k;
  EXPECT_EQ(a.q_b_n.coeffs(), b.q_b_n.coeffs()) << "sample " << k;
  EXPECT_EQ(a.euler.heading, b.euler.heading) << "sample " << k;
  EXPECT_EQ(a.euler.pitch, b.euler.pitch) << "sample " << k;
  EXPECT_EQ(a.euler.roll, b.euler.roll) << "sample " << k;
  EXPECT_EQ(a.sigma_euler.heading, b.sigma_euler.heading) << "sample " << k;
  EXPECT_EQ(a.x, b.x) << "sample " << k;
  EXPECT_EQ(a.sigma, b.sigma) << "sample " << k;
  EXPECT_EQ(a.theta, b.theta) << "sample " << k;
  EXPECT_EQ(a.bank_weights, b.bank_weights) << "sample " << k;
}

TEST(EstimatorPublishFirst, HalvesGiveProcessExactlyAndTheEarlyAttitudeLacksOnlyOneStep) {
  // GIVEN 60 s still then the paper's motion to 150 s, a bank of 4, IMU B flagged now and
  // then, 2 s of samples lost (a gap) and one sample repeated (time not increasing)
  sim::SimOptions so;
  so.duration = 150.0;
  so.profile.still_duration = 60.0;
  sim::RigSimulator rig(so);
  EstimatorOptions o;
  o.bank.size = 4;
  TwinEstimator whole(o), halves(o);
  SyncedSample s;
  TruthRow truth;
  Estimate a, b;
  AttitudeEstimate early;
  double sum2_early = 0.0, sum2_final = 0.0, sum2_step = 0.0, sum2_rate = 0.0, worst_step = 0.0;
  std::size_t k = 0, compared = 0, levelled = 0;
  // Nothing placed yet: update() has nothing to do.
  EXPECT_FALSE(halves.update(b));
  SyncedSample previous;
  while (rig.next(s, truth)) {
    const std::size_t i = k++;
    if (i >= 10000 && i < 10200) continue;
    SyncedSample x = i == 12001 ? previous : s;
    if (i % 997 == 0) x.valid_b = false;
    previous = s;
    // WHEN one estimator processes each sample whole and the other in its two halves
    const bool placed_whole = whole.process(x, a);
    const bool placed = halves.integrate(x, early);
    ASSERT_EQ(placed, placed_whole) << "sample " << i;
    if (!placed) {
      EXPECT_FALSE(halves.update(b)) << "sample " << i;
      continue;
    }
    ASSERT_TRUE(halves.update(b));
    EXPECT_FALSE(halves.update(b)) << "update() twice for one sample";
    // THEN the halves give process()'s estimate to the bit
    expect_same(a, b, i);
    ++compared;
    // AND the early attitude is at the same time and mode, as accurate as the final one
    // (it lacks only this step's correction)
    EXPECT_EQ(early.t, a.t);
    EXPECT_EQ(early.mode, a.mode) << "sample " << i;
    if (a.mode == Mode::kAlignment) continue;
    ++levelled;
    Estimate e = a;
    e.euler = early.euler;
    const double err_early = testing::max_attitude_error(e, truth), err_final = testing::max_attitude_error(a, truth);
    sum2_early += err_early * err_early;
    sum2_final += err_final * err_final;
    const double d = early.q_b_n.angularDistance(a.q_b_n);
    sum2_step += d * d;
    worst_step = std::max(worst_step, d);
    const double dw = (early.omega_nb_b - whole.omega_nb_b()).norm();
    sum2_rate += dw * dw;
    // (omega_ib_b - omega_nb_b: the Earth rate in body axes, turned by the attitude's difference)
    EXPECT_LT((early.omega_ib_b - early.omega_nb_b - (whole.omega_ib_b() - whole.omega_nb_b())).norm(), 1e-6);
    EXPECT_LT((early.f_ib_b - whole.f_ib_b()).norm(), 0.01) << "sample " << i;
    EXPECT_LT(std::abs(early.sigma_euler.heading / a.sigma_euler.heading - 1.0), 0.5) << "sample " << i;
  }
  EXPECT_EQ(halves.stats().filter_steps, whole.stats().filter_steps);
  EXPECT_EQ(halves.stats().samples, whole.stats().samples);
  EXPECT_EQ(halves.stats().invalid_samples, whole.stats().invalid_samples);
  EXPECT_EQ(halves.stats().gaps, 1u);
  EXPECT_GT(compared, 14000u);
  ASSERT_GT(levelled, 13000u);
  const auto n = static_cast<double>(levelled);
  const double rms_early = std::sqrt(sum2_early / n), rms_final = std::sqrt(sum2_final / n);
  const double rms_step = std::sqrt(sum2_step / n), rms_rate = std::sqrt(sum2_rate / n);
  std::printf(
      "attitude error RMS: early %.4f deg, final %.4f deg; early - final: RMS %.2g rad, largest %.2g rad; "
      "omega_nb_b RMS %.2g rad/s\n",
      rms_early / kDeg, rms_final / kDeg, rms_step, worst_step, rms_rate);
  EXPECT_LT(rms_early, 1.02 * rms_final);
  // One step's correction: ~1e-4 rad while the filter tracks, a few mrad as the motion
  // starts (the heading becomes observable).
  EXPECT_LT(rms_step, 2e-4);
  EXPECT_LT(worst_step, 0.01);
  EXPECT_LT(rms_rate, 1e-3);
}

TEST(EstimatorPublishFirst, ASampleWithoutItsUpdateGetsItWithTheNext) {
  // GIVEN 30 s of the still scenario
  sim::SimOptions so;
  so.duration = 30.0;
  so.profile.kind = sim::ProfileKind::kStill;
  sim::RigSimulator rig(so);
  TwinEstimator whole, halves;
  SyncedSample s;
  TruthRow truth;
  Estimate a, b;
  AttitudeEstimate early;
  std::size_t k = 0;
  while (rig.next(s, truth)) {
    // WHEN every 50th sample is integrated without its update()
    ASSERT_TRUE(whole.process(s, a));
    ASSERT_TRUE(halves.integrate(s, early));
    if (++k % 50 != 0) {
      ASSERT_TRUE(halves.update(b));
    }
  }
  if (k % 50 == 0) {
    ASSERT_TRUE(halves.update(b));  // (the last sample was one of them)
  }
  // THEN no filter step was skipped and the estimate is process()'s
  EXPECT_EQ(halves.stats().filter_steps, whole.stats().filter_steps);
  EXPECT_GT(whole.stats().filter_steps, 2900u);
  expect_same(a, b, k);
}

}  // namespace
}  // namespace twinspin
