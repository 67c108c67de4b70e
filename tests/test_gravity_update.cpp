// The tilt (gravity) update (fusion/gravity_update.h): its rows against the exact
// measurement function, x-io Fusion's rejection trigger, a sustained acceleration that
// must not tilt the estimate, a long run whose tilt stays bounded, and the switch that
// turns the updates off.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "fusion/gravity_update.h"
#include "fusion/twin_estimator.h"
#include "sensors/sim/rig_simulator.h"
#include "sensors/truth_state.h"
#include "tests/support/estimator_pair.h"

namespace twinspin {
namespace {

using namespace state;

TEST(GravityUpdate, RowsAreTheDerivativeOfTheMeasurement) {
  // GIVEN the exact measurement (exp([[psi]]) [0, 0, g])_EN at a few attitude errors
  const double g = 9.81;
  for (const Vec3& psi0 : {Vec3(0.0, 0.0, 0.0), Vec3(2e-4, -1e-4, 3e-3), Vec3(-1e-3, 5e-4, -0.02)}) {
    const TiltMeasurement m = tilt_measurement(Vec3(0.0, 0.0, g), psi0, g);
    // WHEN it is differentiated numerically
    const double h = 1e-6;
    for (int k = 0; k < kNF; ++k) {
      Eigen::Vector2d d = Eigen::Vector2d::Zero();
      if (k >= kPsi && k < kPsi + 3) {
        Vec3 up = psi0, dn = psi0;
        up(k - kPsi) += h;
        dn(k - kPsi) -= h;
        d = (tilt_measurement_exact(up, g) - tilt_measurement_exact(dn, g)) / (2.0 * h);
      }
      // THEN the rows agree to the linearisation's order (|psi0| g)
      for (int i = 0; i < 2; ++i) EXPECT_NEAR(m.H[i](k), d(i), 2.0 * g * psi0.norm() + 1e-7) << i << " " << k;
    }
    // and the innovation is the measurement less h(psi0) to the same order
    const Eigen::Vector2d z(0.3, -0.2);
    const TiltMeasurement mz = tilt_measurement(Vec3(z.x(), z.y(), g), psi0, g);
    EXPECT_LT((mz.innovation - (z - tilt_measurement_exact(psi0, g))).norm(), g * psi0.squaredNorm() + 1e-12);
  }
}

TEST(GravityUpdate, RejectionRecoversAsXioFusionDoes) {
  // GIVEN the trigger with a 10 s recovery period and 1 s intervals
  AccelerationRejection r(10.0);
  // WHEN every interval is rejected, THEN none is used for the period ...
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(r.next(true, 1.0)) << i;
  // ... and the next one starts the recovery: used although rejected
  EXPECT_TRUE(r.next(true, 1.0));
  EXPECT_TRUE(r.recovering());
  EXPECT_TRUE(r.next(true, 1.0));
  // An accepted interval counts nine down; the recovery lasts until the trigger is 0
  EXPECT_TRUE(r.next(false, 1.0));
  EXPECT_TRUE(r.recovering());
  EXPECT_TRUE(r.next(false, 1.0));
  EXPECT_FALSE(r.recovering());
  EXPECT_EQ(r.trigger(), 0.0);
  // Rejections mixed with acceptances (one in five accepted) never trigger it
  AccelerationRejection mixed(10.0);
  for (int i = 0; i < 200; ++i) EXPECT_EQ(mixed.next(i % 5 != 0, 1.0), i % 5 == 0) << i;
}

sim::SimOptions pushed_run() {
  // A still vehicle pushed level along its heading at 0.5 m/s^2 for 60 s from 300 s.
  sim::SimOptions so;
  so.seed = 2;
  so.duration = 420.0;
  so.profile.kind = sim::ProfileKind::kStill;
  so.profile.still_accel = 0.5;
  so.profile.still_accel_start = 300.0;
  so.profile.still_accel_duration = 60.0;
  return so;
}

struct TiltChange {
  double max_change = 0.0;  // rad, largest change of the pitch or roll error from 290 s on
  EstimatorStats stats;
};

TiltChange tilt_change(const EstimatorOptions& o) {
  sim::RigSimulator rig(pushed_run());
  TwinEstimator est(o);
  SyncedSample s;
  TruthRow t;
  Estimate e;
  TiltChange r;
  double ref_pitch = 0.0, ref_roll = 0.0;
  bool ref = false;
  while (rig.next(s, t)) {
    EXPECT_TRUE(est.process(s, e));
    if (t.t < 290.0) continue;
    const double dp = wrap_pi(e.euler.pitch - t.euler.pitch), dr = wrap_pi(e.euler.roll - t.euler.roll);
    if (!ref) {
      ref_pitch = dp;
      ref_roll = dr;
      ref = true;
    }
    r.max_change = std::max({r.max_change, std::abs(dp - ref_pitch), std::abs(dr - ref_roll)});
  }
  r.stats = est.stats();
  return r;
}

TEST(GravityUpdate, SustainedAccelerationDoesNotTiltTheEstimate) {
  // GIVEN the default estimator (the tilt update on)
  // WHEN the vehicle is pushed at 0.5 m/s^2 for 60 s
  const TiltChange on = tilt_change(EstimatorOptions{});
  // THEN the tilt estimate moves by less than 0.1 deg: the push was rejected
  EXPECT_LT(on.max_change, 0.1 * kDeg);
  EXPECT_GE(on.stats.gravity_rejected, 55u);
  EXPECT_EQ(on.stats.gravity_recovered, 0u);
  // (the intervals before the push: used, or skipped once the tilt sigma is at its floor)
  EXPECT_GT(on.stats.gravity_used, 20u);
  EXPECT_GT(on.stats.gravity_used + on.stats.gravity_skipped, 250u);
  // and with the rejection and the gate opened the same push does tilt it (the test sees it)
  EstimatorOptions open;
  open.gravity.rejection = 90.0 * kDeg;
  open.gravity.nis_gate = 1e12;
  const TiltChange opened = tilt_change(open);
  EXPECT_GT(opened.max_change, 0.5 * kDeg);
}

TEST(GravityUpdate, TiltStaysBoundedInALongMovingRun) {
  // GIVEN the paper scenario (600 s still, then the motion) for 2 h, both updates on
  sim::SimOptions so;
  so.seed = 1;
  so.duration = 7200.0;
  sim::RigSimulator rig(so);
  TwinEstimator est;
  SyncedSample s;
  TruthRow t;
  Estimate e;
  double worst = 0.0, worst_ratio = 0.0;
  while (rig.next(s, t)) {
    ASSERT_TRUE(est.process(s, e));
    if (t.t < 60.0) continue;
    // WHEN pitch and roll are compared with the truth over the run
    const double dp = std::abs(wrap_pi(e.euler.pitch - t.euler.pitch));
    const double dr = std::abs(wrap_pi(e.euler.roll - t.euler.roll));
    worst = std::max({worst, dp, dr});
    worst_ratio = std::max({worst_ratio, dp / e.sigma_euler.pitch, dr / e.sigma_euler.roll});
  }
  // THEN they stay within 0.3 deg (the gyros alone drift past it on this seed) ...
  EXPECT_LT(worst, 0.3 * kDeg);
  EXPECT_GT(est.stats().gravity_used, 3000u);
  // ... and the reported sigma is not absurdly small against them
  EXPECT_LT(worst_ratio, 10.0);
}

TEST(GravityUpdate, SwitchedOffNothingOfTheUpdatesRuns) {
  // GIVEN the estimator with both updates off and one with both on but never applicable
  // (an interval longer than the run; tables stopped, still: the Earth-rate gate shut)
  sim::SimOptions so;
  so.seed = 4;
  so.duration = 120.0;
  so.profile.kind = sim::ProfileKind::kStill;
  EstimatorOptions off;
  off.gravity.enabled = false;
  off.earth_rate.enabled = false;
  EstimatorOptions idle;
  idle.gravity.interval = 1e6;
  idle.earth_rate.nis_gate = -1.0;
  TwinEstimator a(off), b(idle);
  TruthRow t;
  Estimate ea, eb;
  // WHEN both run over the same samples
  testing::run_pair(so, a, b, ea, eb, t,
                    [](const SyncedSample& s, const TruthRow&, const Estimate& x, const Estimate& y) {
                      // THEN their estimates are identical: the bookkeeping of the updates changes nothing
                      ASSERT_EQ(x.x, y.x) << s.t;
                      ASSERT_EQ(x.q_b_n.coeffs(), y.q_b_n.coeffs()) << s.t;
                    });
  EXPECT_EQ(a.stats().gravity_used + a.stats().earth_rate_used + a.stats().earth_rate_rejected, 0u);
  EXPECT_GT(b.stats().earth_rate_rejected, 1000u);
}

}  // namespace
}  // namespace twinspin
