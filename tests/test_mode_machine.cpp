// The mode logic: GIVEN a state of the estimator and of the GNSS input, WHEN a command
// arrives, THEN it is accepted (with the action the core carries out) or refused with
// the right reason.
#include <gtest/gtest.h>

#include "daemon/mode_machine.h"

using namespace twinspin;
using namespace twinspin::daemon;

namespace {
constexpr std::int64_t kS = 1'000'000'000;
EstimatorView autonomous_still() {
  EstimatorView v;
  v.mode = Mode::kAutonomous;
  v.alignment.aligning = false;
  v.alignment.still_known = true;
  v.alignment.still = true;
  return v;
}
EstimatorView autonomous_moving() {
  EstimatorView v = autonomous_still();
  v.alignment.still = false;
  v.alignment.rate_rms = 3.0 * kDeg;
  return v;
}
CommandRequest cmd(const char* name) { return {name, false, 0.0}; }
CommandRequest calibrate(double duration_s = 0.0, double rate = 0.0) {
  CommandRequest c{"calibrate.encoders"};
  c.duration_s = duration_s;
  c.table_rate = rate;
  return c;
}
}  // namespace

TEST(ModeMachine, GnssAidedIsRefusedWithoutFixesAndAcceptedWhileTheyArrive) {
  ModeMachine m({});
  CommandResult r = m.handle(cmd("mode.gnss_aided"), autonomous_still(), 10 * kS);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("no GNSS fix"), std::string::npos) << r.reason;

  m.gnss_fix(10 * kS);
  r = m.handle(cmd("mode.gnss_aided"), autonomous_still(), 11 * kS);
  EXPECT_TRUE(r.accepted) << r.reason;
  EXPECT_TRUE(m.gnss_requested());
  // The published mode is the estimator's: autonomous until it starts aiding.
  bool left = false;
  EXPECT_EQ(m.update(Mode::kAutonomous, 11 * kS, &left), Mode::kAutonomous);
  EXPECT_FALSE(left);
  EXPECT_EQ(m.update(Mode::kGnssAided, 11 * kS, &left), Mode::kGnssAided);
  // THEN the estimator falls back (its own timeout): the request ends with it, once.
  EXPECT_EQ(m.update(Mode::kAutonomous, 11 * kS, &left), Mode::kAutonomous);
  EXPECT_TRUE(left);
  EXPECT_FALSE(m.gnss_requested());
  EXPECT_EQ(m.gnss_fixes(), 1u);
  // A request whose fixes stop before the estimator starts aiding ends too.
  m.gnss_fix(12 * kS);
  ASSERT_TRUE(m.handle(cmd("mode.gnss_aided"), autonomous_still(), 12 * kS).accepted);
  left = false;
  EXPECT_EQ(m.update(Mode::kAutonomous, 20 * kS, &left), Mode::kAutonomous);
  EXPECT_TRUE(left);
  // mode.autonomous while aided: the core ends the estimator's aiding.
  m.gnss_fix(21 * kS);
  ASSERT_TRUE(m.handle(cmd("mode.gnss_aided"), autonomous_still(), 21 * kS).accepted);
  EstimatorView aided = autonomous_still();
  aided.mode = Mode::kGnssAided;
  r = m.handle(cmd("mode.autonomous"), aided, 21 * kS);
  EXPECT_TRUE(r.accepted);
  EXPECT_EQ(r.action, Action::kEndGnss);
  EXPECT_FALSE(m.gnss_requested());
}

TEST(ModeMachine, DuringAlignmentAutonomousAsksTheEstimatorToFinishAndGnssIsRefused) {
  ModeMachine m({});
  m.gnss_fix(1 * kS);
  EstimatorView levelling;
  levelling.mode = Mode::kAlignment;
  levelling.alignment.aligning = true;
  levelling.alignment.waiting_for = AlignmentWait::kLevelling;
  levelling.alignment.elapsed = 4.0;
  CommandResult r = m.handle(cmd("mode.gnss_aided"), levelling, 1 * kS);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("alignment not finished (waiting for: levelling, 4 s"), std::string::npos) << r.reason;
  // mode.autonomous is the "finish on command": the core asks the estimator, which may refuse.
  r = m.handle(cmd("mode.autonomous"), levelling, 1 * kS);
  EXPECT_TRUE(r.accepted) << r.reason;
  EXPECT_EQ(r.action, Action::kFinishAlignment);
  EXPECT_EQ(m.update(Mode::kAlignment, 1 * kS), Mode::kAlignment);
}

TEST(ModeMachine, AlignmentNeedsAStillVehicleAndAValidHeadingAndKeepsTheHeadingWithoutOne) {
  ModeMachine m({});
  EstimatorView fast = autonomous_still();
  fast.body_rate = 2.0 * kDeg;
  CommandResult r = m.handle(cmd("mode.alignment"), fast, 0);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("moving (2 deg/s"), std::string::npos) << r.reason;
  r = m.handle(cmd("mode.alignment"), autonomous_moving(), 0);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("moving (stillness test"), std::string::npos) << r.reason;

  r = m.handle(cmd("mode.alignment"), autonomous_still(), 0);
  EXPECT_TRUE(r.accepted);
  EXPECT_EQ(r.action, Action::kRealign);
  EXPECT_FALSE(r.heading.has_value());  // the estimator keeps its heading
  EXPECT_NE(r.reason.find("heading kept"), std::string::npos) << r.reason;

  r = m.handle({"mode.alignment", true, 90.0 * kDeg}, autonomous_still(), 0);
  EXPECT_TRUE(r.accepted);
  ASSERT_TRUE(r.heading.has_value());
  EXPECT_DOUBLE_EQ(*r.heading, 90.0 * kDeg);

  r = m.handle({"mode.alignment", true, std::nan("")}, autonomous_still(), 0);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("heading"), std::string::npos) << r.reason;
}

TEST(ModeMachine, EncoderCalibrationNeedsAStillVehicleTablesAndSaneArguments) {
  ModeOptions o;
  o.calibration_duration_s = 600.0;
  o.calibration_rate = 36.0 * kDeg;
  ModeMachine m(o);
  // Defaults from the options.
  CommandResult r = m.handle(calibrate(), autonomous_still(), 0);
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_EQ(r.action, Action::kCalibrateEncoders);
  EXPECT_DOUBLE_EQ(r.duration_s, 600.0);
  EXPECT_DOUBLE_EQ(r.table_rate, 36.0 * kDeg);
  r = m.handle(calibrate(120.0, -20.0 * kDeg), autonomous_still(), 0);
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_DOUBLE_EQ(r.table_rate, -20.0 * kDeg);

  struct Case {
    CommandRequest c;
    EstimatorView v;
    const char* expect;
  };
  EstimatorView aligning = autonomous_still();
  aligning.mode = Mode::kAlignment;
  aligning.alignment.aligning = true;
  EstimatorView unknown = autonomous_still();
  unknown.alignment.still_known = false;
  EstimatorView busy = autonomous_still();
  busy.calibrating = true;
  busy.calibration_progress = 0.42;
  EstimatorView no_tables = autonomous_still();
  no_tables.tables = false;
  const Case cases[] = {
      {calibrate(), autonomous_moving(), "moving (stillness test"},
      {calibrate(), unknown, "stillness is not yet known"},
      {calibrate(), aligning, "alignment in progress"},
      {calibrate(), busy, "already running (42 %)"},
      {calibrate(), no_tables, "no motor backend"},
      {calibrate(5.0), autonomous_still(), "duration must be within 10 .. 7200 s, got 5 s"},
      {calibrate(0.0, 1000.0 * kDeg), autonomous_still(), "table rate must be within 1 .. 360 deg/s"},
      {calibrate(30.0, 36.0 * kDeg), autonomous_still(), "3 revolutions; the fit needs at least 5"},
  };
  for (const Case& k : cases) {
    r = m.handle(k.c, k.v, 0);
    EXPECT_FALSE(r.accepted) << k.expect;
    EXPECT_EQ(r.action, Action::kNone);
    EXPECT_NE(r.reason.find(k.expect), std::string::npos) << r.reason;
  }
  // While calibrating, no re-alignment either.
  r = m.handle(cmd("mode.alignment"), busy, 0);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("calibration is running (42 %)"), std::string::npos) << r.reason;
}

TEST(ModeMachine, UnknownCommandsAreRefusedByName) {
  ModeMachine m({});
  const CommandResult r = m.handle(cmd("mode.warp_drive"), autonomous_still(), 0);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("unknown command 'mode.warp_drive'"), std::string::npos) << r.reason;
  EXPECT_FALSE(m.handle(cmd(""), autonomous_still(), 0).accepted);
}
