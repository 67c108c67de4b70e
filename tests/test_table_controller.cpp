// The tables: the limited profile of the modulation law, the simulated table (inertia,
// missed steps on overload), and the controller on it — homing on the index, following
// the law smoothly with the encoder's correction, stall detection.
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "motor/simulated_table.h"
#include "motor/table_controller.h"
#include "motor/table_profile.h"
#include "tests/support/table_rig.h"

namespace twinspin::motor {
namespace {

constexpr double kPi = std::numbers::pi;

ModulationLaw paper_law() {
  return {};  // A = pi/2, T = 20 s (MODEL.md §1)
}

TEST(TableProfile, StaysWithinTheRateAndAccelerationLimits) {
  ProfileLimits lim;
  lim.max_rate_rad_s = 0.3;    // below the law's peak pi/2 * 2 pi / 20 = 0.494 rad/s
  lim.max_accel_rad_s2 = 0.1;  // below its peak pi/2 * (2 pi / 20)^2 = 0.155 rad/s^2
  TableProfile p(paper_law(), lim);
  p.reset(0.0, 0.0, 0.0);
  const double dt = 0.002;
  Reference prev = p.update(dt);
  double peak_rate = 0.0, peak_accel = 0.0;
  for (int k = 2; k < 30000; ++k) {  // 60 s
    const double t = k * dt;
    const Reference r = p.update(t);
    peak_rate = std::max(peak_rate, std::abs(r.rate));
    peak_accel = std::max(peak_accel, std::abs(r.rate - prev.rate) / dt);
    EXPECT_NEAR(r.angle - prev.angle, 0.5 * (r.rate + prev.rate) * dt, 1e-12);
    prev = r;
  }
  EXPECT_LE(peak_rate, 0.3 + 1e-12);
  EXPECT_LE(peak_accel, 0.1 + 1e-9);
  EXPECT_GT(peak_rate, 0.29) << "the limit is used, not avoided";
  EXPECT_GT(peak_accel, 0.099);
}

TEST(TableProfile, ConvergesOntoTheLawWithoutOvershootWhenTheLimitsAllowIt) {
  ProfileLimits lim;
  lim.max_rate_rad_s = 1.5;
  lim.max_accel_rad_s2 = 1.0;
  ModulationLaw law = paper_law();
  TableProfile p(law, lim);
  p.reset(0.0, 0.6, 0.0);  // the table is 0.6 rad off the law's start
  double worst_late = 0.0;
  for (int k = 1; k < 20000; ++k) {  // 40 s
    const double t = k * 0.002;
    const Reference r = p.update(t);
    if (t > 5.0) worst_late = std::max(worst_late, std::abs(r.angle - law.angle(t)));
  }
  EXPECT_LT(worst_late, 1e-3);

  // A constant-rate law from standstill: the rate ramps at the acceleration limit.
  ModulationLaw spin;
  spin.kind = ModulationLaw::Kind::kConstantRate;
  spin.rate = 1.0;
  TableProfile q(spin, lim);
  q.reset(0.0, 0.0, 0.0);
  double t_reach = -1.0, peak = 0.0;
  for (int k = 1; k < 10000; ++k) {  // 10 s
    const double t = k * 0.001;
    const Reference r = q.update(t);
    if (t_reach < 0.0 && r.rate >= 0.999) t_reach = t;
    peak = std::max(peak, r.rate);
  }
  EXPECT_NEAR(t_reach, 1.0, 0.01);  // 1 rad/s at 1 rad/s^2
  EXPECT_LE(peak, 1.5 + 1e-12);
}

TEST(SimulatedTable, FollowsStepsAndMissesThemWhenOverloaded) {
  SimulatedTable table;
  table.enable(true);
  table.set_rate(1600.0);  // half a revolution per second
  table.advance_to(2.0);
  EXPECT_EQ(table.position(), 3200);
  EXPECT_NEAR(table.angle(), 2.0 * kPi, 2.0 * table.step_angle());
  EXPECT_EQ(table.missed_steps(), 0);

  SimulatedTable loaded;
  loaded.enable(true);
  loaded.set_load_torque(0.6);  // more than the 0.4 N m holding torque
  loaded.set_rate(1600.0);
  loaded.advance_to(1.0);
  EXPECT_GT(loaded.missed_steps(), 1000);
  EXPECT_LT(std::abs(loaded.angle()), 0.2) << "it cannot turn against the load";
}

using Rig = twinspin::testing::TableRig;

TEST(TableController, HomesOnTheIndexThenFollowsTheLawSmoothly) {
  SimulatedTableOptions so;
  so.start_angle_rad = -0.4;  // 23° short of the index
  Rig rig({}, so);
  rig.controller.start(rig.read(), /*home=*/true);
  EXPECT_EQ(rig.controller.status().state, TableState::kHoming);
  rig.run(3.0);
  ASSERT_EQ(rig.controller.status().state, TableState::kRunning) << rig.controller.status().message;
  const double t_law = rig.table.time();
  double worst = 0.0, peak_correction = 0.0;
  for (int k = 1; k < 30000; ++k) {  // 60 s of the law
    rig.run(t_law + k * 0.002);
    const double t = rig.table.time();
    if (t > t_law + 10.0) worst = std::max(worst, std::abs(rig.table.angle() - rig.controller.law_angle(t)));
    peak_correction = std::max(peak_correction, std::abs(rig.controller.status().correction));
  }
  EXPECT_EQ(rig.controller.status().state, TableState::kRunning);
  EXPECT_EQ(rig.table.missed_steps(), 0);
  // The law starts where homing left the table (at the index, at the homing rate), so
  // the reference converges onto it within a few seconds; then the table follows it to a
  // few encoder counts plus the reference's own lag.
  RecordProperty("law_tracking_worst_deg", std::to_string(worst * 180.0 / kPi));
  EXPECT_LT(worst, 0.01) << "worst " << worst * 180.0 / kPi << " deg";
  EXPECT_LE(peak_correction, rig.controller.options().max_correction_rad_s + 1e-12);
  EXPECT_LT(rig.controller.status().peak_following_error, rig.controller.options().stall_threshold_rad);
  // Never beyond the profile's rate limit (plus the correction), in steps.
  EXPECT_LE(rig.peak_step_rate * rig.table.step_angle(), 1.0 + 0.05 + 1e-9);
}

TEST(TableController, AJammedTableIsStoppedAndReported) {
  Rig rig;
  rig.index_seen = true;
  rig.controller.start(rig.read(), /*home=*/false);
  rig.run(10.0);  // half a period of the law: the table passes zero at its peak rate
  ASSERT_EQ(rig.controller.status().state, TableState::kRunning);
  rig.table.set_jammed(true);
  const double t_jam = rig.table.time();
  rig.run(13.0);
  const TableStatus& s = rig.controller.status();
  EXPECT_EQ(s.state, TableState::kStalled);
  EXPECT_EQ(s.stalls, 1u);
  EXPECT_FALSE(rig.table.enabled()) << "the motor is freed";
  EXPECT_EQ(rig.table.rate(), 0.0);
  EXPECT_NE(s.message.find("stalled"), std::string::npos);
  // Detected: the steps go on at ~0.49 rad/s, 2° take ~70 ms, then 0.3 s must pass.
  EXPECT_LT(s.t - t_jam, 0.6);
  EXPECT_GE(s.t - t_jam, 0.3);
}

TEST(TableController, MissedStepsUnderOverloadAreAStall) {
  Rig rig;
  rig.index_seen = true;
  rig.controller.start(rig.read(), /*home=*/false);
  rig.run(3.0);
  rig.table.set_load_torque(0.45);  // beyond the holding torque: the rotor slips
  rig.run(6.0);
  EXPECT_GT(rig.table.missed_steps(), 0);
  EXPECT_EQ(rig.controller.status().state, TableState::kStalled) << rig.controller.status().message;
}

TEST(TableController, HomingWithoutAnIndexFails) {
  TableControllerOptions o;
  o.homing_timeout_s = 2.0;
  Rig r2(o);
  r2.index_angle = 10.0;  // the index is never reached in 2 s at 0.3 rad/s
  r2.controller.start(r2.read(), true);
  r2.run(2.5);
  EXPECT_EQ(r2.controller.status().state, TableState::kHomingFailed);
  EXPECT_FALSE(r2.table.enabled());
}

TEST(TableController, ALawChangeGoesThroughTheProfileLimitsFromWhereTheTableIs) {
  // GIVEN a homed table on the paper law
  SimulatedTableOptions so;
  so.start_angle_rad = -0.2;
  TableControllerOptions o;
  o.limits.max_rate_rad_s = 0.8;
  o.limits.max_accel_rad_s2 = 0.5;
  Rig rig(o, so);
  rig.controller.start(rig.read(), /*home=*/true);
  rig.run(5.0);
  ASSERT_EQ(rig.controller.status().state, TableState::kRunning) << rig.controller.status().message;
  // WHEN the law becomes a constant rate above the limit (a calibration run asks for 1.2 rad/s)
  ModulationLaw constant;
  constant.kind = ModulationLaw::Kind::kConstantRate;
  constant.rate = 1.2;
  const double before = rig.controller.status().reference.rate;
  rig.controller.set_law(constant, rig.read());
  // THEN the reference's rate changes within the acceleration limit and ends at the rate limit
  double worst_accel = 0.0, last_rate = before, last_t = rig.table.time();
  for (int k = 1; k <= 5000; ++k) {  // 10 s
    rig.run(last_t + 0.002);
    const double rate = rig.controller.status().reference.rate;
    worst_accel = std::max(worst_accel, std::abs(rate - last_rate) / (rig.table.time() - last_t));
    last_rate = rate;
    last_t = rig.table.time();
  }
  EXPECT_EQ(rig.controller.status().state, TableState::kRunning) << rig.controller.status().message;
  EXPECT_LE(worst_accel, o.limits.max_accel_rad_s2 * 1.001);
  EXPECT_NEAR(rig.controller.status().reference.rate, o.limits.max_rate_rad_s, 1e-9);
  EXPECT_NEAR(rig.table.angular_rate(), o.limits.max_rate_rad_s, 0.05);
  EXPECT_EQ(rig.table.missed_steps(), 0);
  // AND back on the modulation it swings about where it was (not back over the turns made)
  const double at_switch = rig.controller.status().reference.angle;
  ASSERT_GT(at_switch, 6.0);  // the constant rate made more than a turn
  rig.controller.set_law(paper_law(), rig.read());
  double farthest = 0.0;
  const double t_switch = rig.table.time();
  for (int k = 1; k <= 20000; ++k) {  // 40 s: two periods of the law
    rig.run(t_switch + k * 0.002);
    farthest = std::max(farthest, std::abs(rig.table.angle() - at_switch));
  }
  EXPECT_EQ(rig.controller.status().state, TableState::kRunning) << rig.controller.status().message;
  EXPECT_LT(farthest, paper_law().amplitude + 1.5);  // the swing, plus the stop from 0.8 rad/s
  EXPECT_GT(farthest, paper_law().amplitude * 0.9);  // and it does swing
}

TEST(TableController, AConstantRateFromTheModulationAtAnyPhaseIsReachedWithoutOvershoot) {
  // GIVEN a table on the paper law with the rig's limits (config/hardware.yaml: 60 deg/s,
  // 60 deg/s^2, gain 2/s), switched to a calibration run's 36 deg/s at 40 points of the
  // law's 20 s period (from -28 deg/s to +28 deg/s)
  constexpr double kDegree = kPi / 180.0;
  const double rate = 36.0 * kDegree;
  ModulationLaw constant;
  constant.kind = ModulationLaw::Kind::kConstantRate;
  constant.rate = rate;
  for (int k = 0; k < 40; ++k) {
    SCOPED_TRACE(k);
    TableControllerOptions o;
    o.limits = {60.0 * kDegree, 60.0 * kDegree, 2.0};
    Rig rig(o);
    rig.index_seen = true;
    rig.controller.start(rig.read(), /*home=*/false);
    const double t_switch = 5.0 + 0.5 * k;
    rig.run(t_switch);
    ASSERT_EQ(rig.controller.status().state, TableState::kRunning) << rig.controller.status().message;
    const double r0 = rig.controller.status().reference.rate;
    // WHEN the law becomes the constant rate
    rig.controller.set_law(constant, rig.read());
    std::vector<double> angle;  // the encoder's, every 2 ms from the switch
    double highest = r0, lowest = r0, t_reached = -1.0;
    for (int n = 1; n <= 5000; ++n) {  // 10 s
      rig.run(t_switch + n * 0.002);
      const double r = rig.controller.status().reference.rate;
      highest = std::max(highest, r);
      lowest = std::min(lowest, r);
      if (t_reached < 0.0 && r == rate) t_reached = n * 0.002;
      angle.push_back(rig.read().angle);
    }
    // THEN the reference's rate ramps straight onto it at the acceleration limit: never
    // beyond it (chasing the angle the ramp lost overshot by up to 24 deg/s) ...
    EXPECT_LE(highest, rate + 1e-12);
    EXPECT_GE(lowest, std::min(r0, rate) - 1e-12);
    EXPECT_NEAR(t_reached, (rate - r0) / o.limits.max_accel_rad_s2, 0.004);
    // ... and from half a second after the ramp on, every 1 s block of the encoder's angle
    // shows the rate within 1 % (the calibration run's check allows 10 %)
    const auto from = static_cast<std::size_t>((t_reached + 0.5) / 0.002);
    for (std::size_t i = from; i + 500 < angle.size(); i += 50) {
      EXPECT_NEAR((angle[i + 500] - angle[i]) / 1.0, rate, 0.01 * rate)
          << "block from " << static_cast<double>(i) * 0.002 << " s";
    }
    EXPECT_EQ(rig.table.missed_steps(), 0);
  }
}

}  // namespace
}  // namespace twinspin::motor
