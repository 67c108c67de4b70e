// The daemon's encoder calibration run (daemon/encoder_calibration_run.h) on two simulated
// tables driven by their controllers with the rig's limits (config/hardware.yaml): the
// tables leave the modulation for the constant rate at any point of the law's period, the
// run waits for the rate and fits; it fails, saying why, when a table jams, when the rate
// is never commanded, and when the vehicle moves.
#include <numbers>

#include <gtest/gtest.h>

#include "daemon/encoder_calibration_run.h"
#include "tests/support/table_rig.h"

namespace twinspin::daemon {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;
constexpr double kRate = 36.0 * kDegree;  // the daemon test's run: 6 revolutions in 60 s
constexpr double kDuration = 60.0;        // s
constexpr double kSampleDt = 0.01;        // s, the rig's 100 Hz

motor::ModulationLaw constant_rate() {
  motor::ModulationLaw law;
  law.kind = motor::ModulationLaw::Kind::kConstantRate;
  law.rate = kRate;
  return law;
}

/// Both tables on the paper law (MODEL.md §1) with the rig's profile limits, fed to a run
/// at 100 Hz: the IMU on each table's axis measures the table's rate (gyro_a.y, gyro_b.x).
struct TwoTables {
  TwoTables() : a(options()), b(options()) {
    for (testing::TableRig* r : {&a, &b}) {
      r->index_seen = true;
      r->controller.start(r->read(), /*home=*/false);
    }
  }
  static motor::TableControllerOptions options() {
    motor::TableControllerOptions o;
    o.limits = {60.0 * kDegree, 60.0 * kDegree, 2.0};
    return o;
  }
  void set_law(const motor::ModulationLaw& law) {
    a.controller.set_law(law, a.read());
    b.controller.set_law(law, b.read());
  }
  /// The next sample (100 Hz) into the run; true when the run ended with it.
  bool feed(EncoderCalibrationRun& run, bool still = true) {
    run_to(t_ + kSampleDt);
    SyncedSample s;
    s.t = t_;
    s.gyro_a.y() = a.table.angular_rate();
    s.gyro_b.x() = b.table.angular_rate();
    s.enc_a = a.read().angle;
    s.enc_b = b.read().angle;
    Stillness verdict;
    verdict.window_full = true;
    verdict.still = still;
    return run.add(s, verdict);
  }
  void run_to(double t) {
    t_ = t;
    a.run(t);
    b.run(t);
  }
  /// Feeds samples until the run ends or `until` (s); true when it ended.
  bool feed_until(EncoderCalibrationRun& run, double until) {
    while (t_ < until) {
      if (feed(run)) return true;
    }
    return false;
  }
  testing::TableRig a, b;
  double t_ = 0.0;
};

TEST(EncoderCalibrationRun, FinishesFromAnyPointOfTheModulationAndWhateverCameBeforeTheChange) {
  // GIVEN both tables on the modulation, the run started `lead` s of samples before the
  // constant rate reaches the tables (in the daemon the motor thread passes the law on
  // while samples queued before the command are still arriving), at 10 points of the
  // period. Before the tables' profile stopped chasing the angle its ramp lost, 5 of these
  // 30 failed as "a table left the commanded rate" (and 15 of a finer grid of 160): the
  // rate overshot after a first block within the tolerance.
  for (int k = 0; k < 10; ++k) {
    for (const double lead : {0.5, 0.75, 2.0}) {
      const double t_switch = 6.0 + 2.0 * k;
      SCOPED_TRACE(::testing::Message() << "switch at " << t_switch << " s, lead " << lead << " s");
      TwoTables tables;
      tables.run_to(t_switch - lead);
      EncoderCalibrationRun run;
      run.start(kDuration, kRate);
      ASSERT_FALSE(tables.feed_until(run, t_switch));
      // WHEN the tables take the constant rate
      tables.set_law(constant_rate());
      const bool ended = tables.feed_until(run, t_switch + kDuration + 10.0);
      // THEN the run finishes with both fits, the measured rates at the commanded one
      ASSERT_TRUE(ended);
      const CalibrationStatus& s = run.status();
      EXPECT_EQ(s.state, CalibrationState::kDone) << to_string(s.failure) << " " << run.fit_reason();
      EXPECT_TRUE(run.result_a().ok) << run.result_a().reason;
      EXPECT_TRUE(run.result_b().ok) << run.result_b().reason;
      EXPECT_NEAR(s.measured_rate_a, kRate, 0.01 * kRate);
      EXPECT_NEAR(s.measured_rate_b, kRate, 0.01 * kRate);
      EXPECT_DOUBLE_EQ(s.progress, 1.0);
    }
  }
}

TEST(EncoderCalibrationRun, AJammedTableEndsItAsRateLost) {
  // GIVEN a run at the rate for 10 s
  TwoTables tables;
  tables.run_to(5.0);
  EncoderCalibrationRun run;
  run.start(kDuration, kRate);
  tables.set_law(constant_rate());
  ASSERT_FALSE(tables.feed_until(run, 15.0));
  ASSERT_TRUE(run.status().at_rate);
  // WHEN table B jams (its controller stops it as stalled)
  tables.b.table.set_jammed(true);
  // THEN the run fails within two blocks, saying a table left the rate
  ASSERT_TRUE(tables.feed_until(run, 17.1));
  EXPECT_EQ(run.status().state, CalibrationState::kFailed);
  EXPECT_EQ(run.status().failure, CalibrationFailure::kRateLost);
  EXPECT_EQ(tables.b.controller.status().state, motor::TableState::kStalled);
}

TEST(EncoderCalibrationRun, ARateNeverCommandedEndsItAsNotReachedAfterTheSettleTimeout) {
  // GIVEN a run whose tables stay on the modulation (the law never reached them)
  TwoTables tables;
  EncoderCalibrationRun run;  // settle_timeout_s 30 s
  run.start(kDuration, kRate);
  // THEN it fails after 30 s of samples, not before
  ASSERT_FALSE(tables.feed_until(run, 29.9));
  ASSERT_TRUE(tables.feed_until(run, 31.1));
  EXPECT_EQ(run.status().failure, CalibrationFailure::kRateNotReached);
  EXPECT_FALSE(run.status().at_rate);
}

TEST(EncoderCalibrationRun, TheVehicleMovingEndsIt) {
  TwoTables tables;
  EncoderCalibrationRun run;
  run.start(kDuration, kRate);
  tables.set_law(constant_rate());
  ASSERT_FALSE(tables.feed_until(run, 5.0));
  // WHEN the stillness detector says the vehicle moves
  ASSERT_TRUE(tables.feed(run, /*still=*/false));
  EXPECT_EQ(run.status().failure, CalibrationFailure::kVehicleMoved);
  EXPECT_STREQ(to_string(run.status().failure), "the vehicle moved");
}

}  // namespace
}  // namespace twinspin::daemon
