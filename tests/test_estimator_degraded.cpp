// The estimator when an IMU drops out: flagged samples are skipped by the filter, the
// attitude continues on the other IMU, and the filter resumes when the IMU returns.
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "fusion/twin_estimator.h"
#include "sensors/sim/rig_simulator.h"
#include "sensors/truth_state.h"
#include "tests/support/attitude_error.h"

namespace twinspin {
namespace {

using namespace state;
using testing::attitude_errors;
using testing::max_attitude_error;

struct Case {
  bool drop_a;     // true: IMU A drops, false: IMU B
  bool realistic;  // the realistic rig's G, tau and table ripple (MODEL.md §11; sim kRealistic)
};

class Degraded : public ::testing::TestWithParam<Case> {};

TEST_P(Degraded, AttitudeContinuesAndFilterResumes) {
  // GIVEN 60 s still + 240 s of the paper's motion, one IMU flagged invalid (and its
  // values NaN) for 10 s in the middle of the motion
  const bool drop_a = GetParam().drop_a;
  sim::SimOptions so;
  so.seed = 21;
  so.duration = 300.0;
  so.profile.still_duration = 60.0;
  if (GetParam().realistic) sim::apply_rig_preset(so, sim::RigPreset::kRealistic);
  sim::RigSimulator rig(so);
  // The shipped filter (the real-rig states of MODEL.md §11 on). The bounds below were set
  // for the thesis' 27 states; the states cost nothing measurable on this scenario at the
  // gap's time without a gap (largest error over 150..160 s, seeds 21..28: 0.10..0.18 deg
  // with them, 0.10..0.25 deg without), so they stand (docs/filter.md, "A gyro row missing").
  TwinEstimator est;
  SyncedSample s;
  TruthRow t;
  Estimate e;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t produced = 0, dropped = 0, steps_before = 0, pseudo_before = 0;
  double worst_in_gap = 0.0, worst_after = 0.0, growth_in_gap = 0.0, psi_var_start = 0.0, psi_var_end = 0.0;
  std::array<double, 3> err_before{};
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
    if (gap) {
      worst_in_gap = std::max(worst_in_gap, max_attitude_error(e, t));
      const std::array<double, 3> d = attitude_errors(e, t);
      for (int i = 0; i < 3; ++i) growth_in_gap = std::max(growth_in_gap, std::abs(wrap_pi(d[i] - err_before[i])));
    }
    if (s.t > 160.0) worst_after = std::max(worst_after, max_attitude_error(e, t));
    if (std::abs(s.t - 160.0) < 1e-9) psi_var_end = est.bank().covariance().block<3, 3>(kPsi, kPsi).trace();
    if (std::abs(s.t - 150.0) < 1e-9) {
      psi_var_start = est.bank().covariance().block<3, 3>(kPsi, kPsi).trace();
      err_before = attitude_errors(e, t);
      steps_before = est.stats().filter_steps;
      pseudo_before = est.stats().pseudo_updates;
    }
    x_true = true_state(t, rig.constants());
  }
  // THEN an estimate comes out for every sample, the dropped samples are
  // counted, the attitude stays within a fraction of a degree through and after the gap,
  EXPECT_EQ(produced, rig.sample_count());
  EXPECT_EQ(est.stats().invalid_samples, dropped);
  // (the bound in the gap is the paper scenario's error when the IMU drops plus what the gap
  // adds; on the realistic rig the gap's own part is checked, below)
  if (!GetParam().realistic) {
    EXPECT_LT(worst_in_gap, 0.2 * kDeg);
  }
  EXPECT_LT(worst_after, 0.3 * kDeg);
  // what the gap itself adds (each angle against its error when the IMU dropped) stays within
  // what one IMU's residual errors give in 10 s: at most 0.10 deg over seeds 21..28 with and
  // without the real-rig states, and on the realistic rig since the IMU left gets the whole
  // specific force in its G term and IMU B its time offset (before: up to 0.51 deg, seed 21
  // 0.17 / 0.15 deg with A / B dropped);
  EXPECT_LT(growth_in_gap, 0.12 * kDeg);
  // the attitude-error covariance grows through the gap with the errors of the IMU that is
  // left, by more than its white noise alone over the 10 s (3 density^2 T; it was frozen
  // before: docs/filter.md, "A gyro row missing"),
  const Vec3 density = drop_a ? est.options().filter.gyro_noise_density_b : est.options().filter.gyro_noise_density_a;
  EXPECT_GT(psi_var_end - psi_var_start, density.squaredNorm() * 10.0);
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

INSTANTIATE_TEST_SUITE_P(OneImuDrops, Degraded,
                         ::testing::Values(Case{true, false}, Case{false, false}, Case{true, true}, Case{false, true}),
                         [](const auto& p) {
                           return std::string(p.param.drop_a ? "ImuA" : "ImuB") +
                                  (p.param.realistic ? "RealisticRig" : "");
                         });

}  // namespace
}  // namespace twinspin
