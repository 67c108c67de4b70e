// The estimator's alignment (MODEL.md §8) and what it carries between runs: the alignment
// waits for a still vehicle and refuses to end while it moves; a re-alignment keeps the
// learnt errors; a learnt prior starts the filters where the last run ended; a change of
// the encoder tables does not make anything jump.
#include <cmath>

#include <gtest/gtest.h>

#include "fusion/twin_estimator.h"
#include "sensors/sim/rig_simulator.h"
#include "sensors/truth_state.h"

namespace twinspin {
namespace {

using namespace state;

sim::SimOptions still_run(double duration, unsigned seed = 3) {
  sim::SimOptions so;
  so.seed = seed;
  so.duration = duration;
  so.profile.kind = sim::ProfileKind::kStill;
  return so;
}

/// Runs the estimator over the simulator, calling f(est, sample, estimate, truth) after
/// each sample.
template <typename F>
void run(sim::RigSimulator& rig, TwinEstimator& est, F&& f) {
  SyncedSample s;
  TruthRow t;
  Estimate e;
  while (rig.next(s, t)) {
    ASSERT_TRUE(est.process(s, e));
    f(est, s, e, t);
  }
}

TEST(Alignment, EndsAfterTheLevellingTimeWhenStill) {
  // GIVEN a still vehicle with the tables turning
  sim::RigSimulator rig(still_run(20.0));
  TwinEstimator est;
  double ended_at = -1.0;
  // WHEN the estimator runs
  run(rig, est, [&](TwinEstimator& x, const SyncedSample& s, const Estimate& e, const TruthRow&) {
    if (ended_at < 0.0 && e.mode == Mode::kAutonomous) ended_at = s.t;
    if (s.t > 3.0 && s.t < 9.0) {
      EXPECT_TRUE(x.alignment().still) << s.t;
      EXPECT_EQ(x.alignment().waiting_for, AlignmentWait::kLevelling) << s.t;
    }
  });
  // THEN it ends right after the levelling time (10 s), never earlier
  EXPECT_GT(ended_at, 10.0);
  EXPECT_LT(ended_at, 10.1);
  EXPECT_FALSE(est.alignment().aligning);
}

TEST(Alignment, PitchRollAndAccelerometerBiasesWithinTheReportedSigma) {
  // GIVEN still vehicles at several tilts (Table 1 errors from each seed; true delta up
  // to 1 deg, not observable while still: the fit carries it as its prior, so its pitch
  // sigma is ~1 deg x |roll|): rolls of 3-4 deg (the fit is used) and of 17-23 deg (the
  // fit is worse than the mean levelling's 0.29 deg, which stands)
  for (unsigned seed = 11; seed < 19; ++seed) {
    const bool steep = seed >= 16;
    sim::SimOptions so = still_run(12.0, seed);
    so.profile.initial = Euler{0.3 * seed, 0.004 * seed, (steep ? -0.022 : -0.005) * seed};
    sim::RigSimulator rig(so);
    TwinEstimator est;
    Estimate at_end;
    TruthRow truth;
    bool ended = false;
    // WHEN the alignment ends by itself
    run(rig, est, [&](TwinEstimator&, const SyncedSample&, const Estimate& e, const TruthRow& t) {
      if (!ended && e.mode == Mode::kAutonomous) {
        at_end = e;
        truth = t;
        ended = true;
      }
    });
    ASSERT_TRUE(ended) << seed;
    // THEN pitch and roll lie within 3.5 of the sigmas the estimate reports, and so do
    // both IMUs' accelerometer biases (within 3.5 of the fit's sigmas)
    EXPECT_LT(std::abs(wrap_pi(at_end.euler.pitch - truth.euler.pitch)), 3.5 * at_end.sigma_euler.pitch) << seed;
    EXPECT_LT(std::abs(wrap_pi(at_end.euler.roll - truth.euler.roll)), 3.5 * at_end.sigma_euler.roll) << seed;
    const AccelAlignment& fit = est.accel_alignment();
    EXPECT_EQ(fit.ok, !steep) << seed << " " << fit.reason;
    if (steep) {
      EXPECT_NEAR(at_end.sigma_euler.pitch, 0.05 / 9.81, 1e-3) << seed;  // the mean levelling's sigma
      continue;
    }
    for (int i = 0; i < 3; ++i) {
      EXPECT_LT(std::abs(fit.bias_a(i) - rig.constants().acc_bias_a(i)), 3.5 * std::sqrt(fit.P(3 + i, 3 + i)))
          << seed << " A " << i;
      EXPECT_LT(std::abs(fit.bias_b(i) - rig.constants().acc_bias_b(i)), 3.5 * std::sqrt(fit.P(6 + i, 6 + i)))
          << seed << " B " << i;
    }
  }
}

TEST(Alignment, WaitsWhileTheVehicleMovesAndRefusesToEndThen) {
  // GIVEN 5 s still, then heading turns of 10 deg/s for 18 s, then still again
  sim::SimOptions so = still_run(60.0);
  so.profile.kind = sim::ProfileKind::kTurns;
  so.profile.still_duration = 5.0;
  so.profile.turn_duration = 18.0;
  so.profile.turn_pause = 60.0;
  sim::RigSimulator rig(so);
  TwinEstimator est;
  AlignmentVerdict during{};
  bool asked = false;
  double ended_at = -1.0;
  run(rig, est, [&](TwinEstimator& x, const SyncedSample& s, const Estimate& e, const TruthRow&) {
    if (!asked && s.t >= 12.0) {
      // WHEN the end of the alignment is commanded in the turn
      during = x.finish_alignment();
      asked = true;
    }
    if (ended_at < 0.0 && e.mode == Mode::kAutonomous) ended_at = s.t;
  });
  // THEN it is refused because the vehicle moves,
  EXPECT_FALSE(during.finished);
  EXPECT_STREQ(during.reason, "vehicle moving");
  // AND the alignment ends by itself only a levelling time after the turn (23 s)
  EXPECT_GT(ended_at, 33.0);
  EXPECT_LT(ended_at, 37.0);
}

TEST(Alignment, EndsOnCommandWhenStillAndNotByItselfWhenToldNotTo) {
  EstimatorOptions o;
  o.alignment.finish_automatically = false;
  sim::RigSimulator rig(still_run(30.0));
  TwinEstimator est(o);
  AlignmentVerdict v{};
  Mode at_20 = Mode::kAutonomous;
  run(rig, est, [&](TwinEstimator& x, const SyncedSample& s, const Estimate& e, const TruthRow&) {
    if (std::abs(s.t - 20.0) < 1e-9) {
      at_20 = e.mode;
      v = x.finish_alignment();
    }
  });
  // Still aligning at 20 s (automatic end off), then the command ends it.
  EXPECT_EQ(at_20, Mode::kAlignment);
  EXPECT_TRUE(v.finished) << v.reason;
  EXPECT_FALSE(est.alignment().aligning);
  EXPECT_STREQ(est.finish_alignment().reason, "not aligning");
}

TEST(Alignment, RealignmentKeepsTheLearntErrorsAndTakesTheNewHeading) {
  // GIVEN 60 s of a still run aligned at heading 0
  sim::SimOptions so = still_run(90.0);
  so.profile.initial.heading = 0.0;
  sim::RigSimulator rig(so);
  TwinEstimator est;
  StateVec x_before = StateVec::Zero(), sigma_before = StateVec::Zero();
  Estimate last;
  run(rig, est, [&](TwinEstimator& x, const SyncedSample& s, const Estimate& e, const TruthRow&) {
    if (std::abs(s.t - 60.0) < 1e-9) {
      x_before = e.x;
      sigma_before = e.sigma;
      // WHEN a re-alignment with heading 0.2 rad starts
      EXPECT_TRUE(x.realign(0.2, 0.01));
    }
    last = e;
  });
  // THEN the biases were not reset (their sigma stays far below the Table 1 prior and
  // the estimate moved by less than its sigma), and the new heading is used
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(last.sigma(kEpsA + i), 0.5 * sigma_before(kEpsA + i) + 0.3 * 0.01 * kDeg) << i;
    EXPECT_LT(std::abs(last.x(kEpsA + i) - x_before(kEpsA + i)), 3.0 * sigma_before(kEpsA + i)) << i;
  }
  EXPECT_EQ(last.mode, Mode::kAutonomous);
  EXPECT_NEAR(last.euler.heading, 0.2, 0.01);
  EXPECT_NEAR(last.sigma_euler.heading, 0.01, 0.005);
}

TEST(Alignment, LearntPriorStartsTheNextRunWhereTheLastEnded) {
  // GIVEN what a 120 s still run learnt
  sim::RigSimulator first(still_run(120.0, 5));
  TwinEstimator a;
  run(first, a, [](TwinEstimator&, const SyncedSample&, const Estimate&, const TruthRow&) {});
  const ErrorPrior learnt = a.learned();
  const char* why = nullptr;
  ASSERT_TRUE(usable(learnt, &why)) << why;
  // WHEN a second run of the same rig (same errors: same seed, fresh start) starts from it
  EstimatorOptions o;
  o.prior = aged(learnt, 10.0, o.filter.theta);
  sim::RigSimulator second(still_run(2.0, 5));
  TwinEstimator b(o);
  Estimate first_estimate;
  bool have = false;
  run(second, b, [&](TwinEstimator& x, const SyncedSample&, const Estimate& e, const TruthRow&) {
    if (!have && x.stats().filter_steps > 0) {
      first_estimate = e;
      have = true;
    }
  });
  ASSERT_TRUE(have);
  // THEN its first estimate is the learnt one with the aged covariance
  for (int i = kErr; i < kN; ++i) {
    EXPECT_NEAR(first_estimate.x(i), learnt.x(i), 0.2 * std::sqrt(o.prior->P(i, i)) + 1e-12) << names()[i];
  }
  const double aged_var = learnt.P(kEpsA + 2, kEpsA + 2) + o.filter.theta * o.filter.theta * 10.0;
  EXPECT_NEAR(first_estimate.sigma(kEpsA + 2), std::sqrt(aged_var), 0.05 * std::sqrt(aged_var));
  EXPECT_LT(first_estimate.sigma(kEpsA + 2), 0.5 * 0.01 * kDeg);  // far below Table 1's 0.01 deg/s
}

TEST(Alignment, UnusablePriorsAreNamed) {
  ErrorPrior p;
  const char* why = nullptr;
  EXPECT_TRUE(usable(p, &why));
  p.P(3, 4) = 1.0;
  EXPECT_FALSE(usable(p, &why));
  EXPECT_STREQ(why, "covariance not symmetric");
  p.P(3, 4) = 0.0;
  p.P(5, 5) = -1.0;
  EXPECT_FALSE(usable(p, &why));
  EXPECT_STREQ(why, "covariance has a negative variance");
  p.P(5, 5) = 0.0;
  p.x(7) = std::nan("");
  EXPECT_FALSE(usable(p, &why));
  EXPECT_STREQ(why, "state not finite");
}

/// RMS error of the table-angle A estimate over (20, 30] s and (31, 50] s of a still run
/// with encoder A's error `harmonics`; `fix` is applied at 30 s. Also the largest heading
/// change per sample over 29..31 s.
struct AngleErrors {
  double before = 0.0, after = 0.0, heading_step = 0.0;
};
AngleErrors angle_errors(const std::vector<EncoderHarmonic>& harmonics, const std::vector<EncoderHarmonic>& fix) {
  sim::SimOptions so = still_run(50.0, 7);
  so.encoder_harmonics_a = harmonics;
  sim::RigSimulator rig(so);
  TwinEstimator est;
  double sq_before = 0.0, sq_after = 0.0, prev_heading = 0.0;
  int n_before = 0, n_after = 0;
  AngleErrors r;
  run(rig, est, [&](TwinEstimator& x, const SyncedSample& s, const Estimate& e, const TruthRow& t) {
    const double err = wrap_pi(e.x(kPhiA) - t.phi_a);
    if (s.t > 20.0 && s.t <= 30.0) {
      sq_before += err * err;
      ++n_before;
    }
    if (s.t > 31.0) {
      sq_after += err * err;
      ++n_after;
    }
    if (s.t > 29.0 && s.t < 31.0) r.heading_step = std::max(r.heading_step, std::abs(e.euler.heading - prev_heading));
    prev_heading = e.euler.heading;
    if (std::abs(s.t - 30.0) < 1e-9) x.set_encoder_corrections(EncoderCorrection(fix), EncoderCorrection{});
  });
  r.before = std::sqrt(sq_before / n_before);
  r.after = std::sqrt(sq_after / n_after);
  return r;
}

TEST(Alignment, NewEncoderTablesCorrectTheAnglesWithoutAnAttitudeJump) {
  // GIVEN a still run whose encoder A has a 0.3 deg first-harmonic error
  const std::vector<EncoderHarmonic> h = {EncoderHarmonic{1, 0.3 * kDeg, 0.0}};
  // WHEN the calibrated table arrives at 30 s
  const AngleErrors cal = angle_errors(h, h);
  // THEN table angle A was off by the harmonic (RMS 0.21 deg) before and much less after
  // (not yet as good as without the error, 0.031 vs 0.007 deg RMS: what the filter learnt
  // from the erroneous angles in the first 30 s takes time to unlearn), and the heading does not
  // jump (its per-sample change on a still base is noise, far below 0.01 deg)
  EXPECT_GT(cal.before, 0.1 * kDeg);
  EXPECT_LT(cal.after, 0.25 * cal.before);
  EXPECT_LT(cal.heading_step, 0.01 * kDeg);
}

}  // namespace
}  // namespace twinspin
