// The mode logic: GIVEN a state of the estimator and of the GNSS input, WHEN a command
// arrives, THEN it is accepted or refused with the right reason.
#include <gtest/gtest.h>

#include "daemon/mode_machine.h"

using namespace twinspin;
using namespace twinspin::daemon;

namespace {
constexpr std::int64_t kS = 1'000'000'000;
EstimatorView autonomous_still() { return {Mode::kAutonomous, 0.0, 0.0}; }
CommandRequest cmd(const char* name) { return {name, false, 0.0}; }
}  // namespace

TEST(ModeMachine, GnssAidedIsRefusedWithoutFixesAndAcceptedWhileTheyArrive) {
  ModeMachine m({});
  CommandResult r = m.handle(cmd("mode.gnss_aided"), autonomous_still(), 10 * kS);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("no GNSS fix"), std::string::npos) << r.reason;

  m.gnss_fix(10 * kS);
  r = m.handle(cmd("mode.gnss_aided"), autonomous_still(), 11 * kS);
  EXPECT_TRUE(r.accepted) << r.reason;
  EXPECT_EQ(m.update(Mode::kAutonomous, 11 * kS), Mode::kGnssAided);
  // THEN the fixes stop: back to autonomous, once.
  bool left = false;
  EXPECT_EQ(m.update(Mode::kAutonomous, 20 * kS, &left), Mode::kAutonomous);
  EXPECT_TRUE(left);
  EXPECT_EQ(m.gnss_fixes(), 1u);
}

TEST(ModeMachine, NothingButAlignmentDuringLevelling) {
  ModeMachine m({});
  m.gnss_fix(1 * kS);
  const EstimatorView levelling{Mode::kAlignment, 0.0, 4.0};
  for (const char* name : {"mode.autonomous", "mode.gnss_aided"}) {
    const CommandResult r = m.handle(cmd(name), levelling, 1 * kS);
    EXPECT_FALSE(r.accepted) << name;
    EXPECT_NE(r.reason.find("alignment not finished (4 s"), std::string::npos) << r.reason;
  }
  EXPECT_EQ(m.update(Mode::kAlignment, 1 * kS), Mode::kAlignment);
}

TEST(ModeMachine, AlignmentNeedsAStillVehicleAndAValidHeading) {
  ModeOptions o;
  o.default_heading = 0.5;
  ModeMachine m(o);
  CommandResult r = m.handle(cmd("mode.alignment"), {Mode::kAutonomous, 2.0 * kDeg, 0.0}, 0);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("moving"), std::string::npos) << r.reason;

  r = m.handle(cmd("mode.alignment"), autonomous_still(), 0);
  EXPECT_TRUE(r.accepted);
  EXPECT_TRUE(r.restart_alignment);
  EXPECT_DOUBLE_EQ(r.heading, 0.5);

  r = m.handle({"mode.alignment", true, 90.0 * kDeg}, autonomous_still(), 0);
  EXPECT_TRUE(r.accepted);
  EXPECT_DOUBLE_EQ(r.heading, 90.0 * kDeg);

  r = m.handle({"mode.alignment", true, std::nan("")}, autonomous_still(), 0);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("heading"), std::string::npos) << r.reason;
}

TEST(ModeMachine, UnknownCommandsAreRefusedByName) {
  ModeMachine m({});
  const CommandResult r = m.handle(cmd("mode.warp_drive"), autonomous_still(), 0);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("unknown command 'mode.warp_drive'"), std::string::npos) << r.reason;
  EXPECT_FALSE(m.handle(cmd(""), autonomous_still(), 0).accepted);
}
