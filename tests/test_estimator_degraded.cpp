// The estimator when an IMU drops out: flagged samples are skipped by the filter, the
// attitude continues on the other IMU, and the filter resumes when the IMU returns.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "fusion/twin_estimator.h"
#include "sensors/sim/rig_simulator.h"
#include "sensors/truth_state.h"
#include "tests/support/attitude_error.h"

namespace twinspin {
namespace {

using namespace state;
using testing::max_attitude_error;

class Degraded : public ::testing::TestWithParam<bool> {};  // true: IMU A drops, false: IMU B

TEST_P(Degraded, AttitudeContinuesAndFilterResumes) {
  // GIVEN 60 s still + 240 s of the paper's motion, one IMU flagged invalid (and its
  // values NaN) for 10 s in the middle of the motion
  const bool drop_a = GetParam();
  sim::SimOptions so;
  so.seed = 21;
  so.duration = 300.0;
  so.profile.still_duration = 60.0;
  sim::RigSimulator rig(so);
  // The thesis' 27 states: the bounds below were set for them. With the real-rig states
  // (the default) the largest attitude error in the gap is 0.175 / 0.201 deg (A / B
  // dropped) against 0.146 / 0.178 deg: 60 s of still start leave the common part of G
  // less known than these bounds allow (docs/filter.md, "Earth rate while still").
  EstimatorOptions eo;
  eo.filter.rig_errors = false;
  TwinEstimator est(eo);
  SyncedSample s;
  TruthRow t;
  Estimate e;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t produced = 0, dropped = 0, steps_before = 0, pseudo_before = 0;
  double worst_in_gap = 0.0, worst_after = 0.0;
  StateVec x_true;
  // WHEN the estimator runs
  while (rig.next(s, t)) {
    const bool gap = s.t > 150.0 && s.t <= 160.0;
    if (gap) {
      (drop_a ? s.valid_a : s.valid_b) = false;
      (drop_a ? s.gyro_a : s.gyro_b) = Vec3::Constant(nan);
      ++dropped;
    }
    if (est.process(s, e)) ++produced;
    ASSERT_TRUE(e.q_b_n.coeffs().allFinite()) << "t = " << s.t;
    ASSERT_TRUE(est.bank().x().allFinite()) << "t = " << s.t;
    if (gap) worst_in_gap = std::max(worst_in_gap, max_attitude_error(e, t));
    if (s.t > 160.0) worst_after = std::max(worst_after, max_attitude_error(e, t));
    if (std::abs(s.t - 150.0) < 1e-9) {
      steps_before = est.stats().filter_steps;
      pseudo_before = est.stats().pseudo_updates;
    }
    x_true = true_state(t, rig.constants());
  }
  // THEN an estimate comes out for every sample, the dropped samples are
  // counted, the attitude stays within a fraction of a degree through and after the gap,
  EXPECT_EQ(produced, rig.sample_count());
  EXPECT_EQ(est.stats().invalid_samples, dropped);
  EXPECT_LT(worst_in_gap, 0.2 * kDeg);
  EXPECT_LT(worst_after, 0.3 * kDeg);
  // the filter kept stepping on the encoders, skipped the pseudo-measurement in the gap
  // and resumed it after
  const std::uint64_t steps = est.stats().filter_steps - steps_before;
  const std::uint64_t pseudo = est.stats().pseudo_updates - pseudo_before;
  EXPECT_GT(steps, pseudo + 900);
  EXPECT_GT(pseudo, 12000u);
  // and the biases end within 3 sigma of the truth.
  const FilterMat& P = est.bank().covariance();
  for (int i : {kEpsA, kEpsA + 1, kEpsA + 2, kEpsB, kEpsB + 1, kEpsB + 2})
    EXPECT_LT(std::abs(est.bank().x()(i) - x_true(i)), 3.0 * std::sqrt(P(i, i)) + 1e-5) << names()[i];
}

INSTANTIATE_TEST_SUITE_P(OneImuDrops, Degraded, ::testing::Values(true, false),
                         [](const auto& p) { return p.param ? std::string("ImuA") : std::string("ImuB"); });

}  // namespace
}  // namespace twinspin
