// twinspind on the emulated rig (config/emulated-rig.yaml), end to end over DDS: the rig's
// drivers, time alignment and table controllers over the register-level MPU6050
// emulators, the encoder emulators and the simulated tables, moved by the simulator's
// scenario on the virtual clock.
//   * start, alignment, autonomous; the attitude a subscriber reads matches the scenario's
//     truth within the simulator end-to-end test's bounds (test_daemon_bus); `twinspinctl
//     status` names the backend; SIGTERM stops the tables;
//   * an encoder calibration run with the emulated tables turning at the constant rate;
//   * named faults (IMU A NACKs, a FIFO overflow on B, a jammed table, dropped encoder
//     edges), each shown by Health while the attitude keeps publishing, and each recovered
//     from once it ends;
//   * the rig's config/twinspin.yaml on this machine (no I2C bus, no GPIO chip): the start
//     fails naming the device and what is missing.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "daemon/bus/transport.h"
#include "daemon/config.h"
#include "daemon/emulated_motion.h"
#include "fusion/frames.h"
#include "tests/support/daemon_runner.h"

using namespace twinspin;
using twinspin::testing::eventually;
using twinspin::testing::json_text;
using twinspin::testing::json_value;
using twinspin::testing::lines_of;
using twinspin::testing::slurp;

namespace {

/// The part of a Health line from "key": on (its first fields are that section's).
std::string section(const std::string& line, const std::string& key) {
  const std::size_t p = line.find("\"" + key + "\": {");
  return p == std::string::npos ? "" : line.substr(p);
}

}  // namespace

class DaemonEmulatedRig : public twinspin::testing::DaemonTest {
 protected:
  /// config/emulated-rig.yaml with the test's ids, on the virtual clock over UDP, the
  /// hardware file of the source tree, and `edits`.
  std::string emulated_config(std::vector<std::pair<std::string, std::string>> edits) {
    edits.insert(edits.begin(), {{"sim.time_scale", "0"},
                                 {"dds.shared_memory", "off"},
                                 {"rig.hardware", fmt::format("{}/config/hardware.yaml", TWINSPIN_SOURCE_DIR)}});
    return write_config(edits, "daemon.yaml", "emulated-rig.yaml");
  }
};

TEST_F(DaemonEmulatedRig, StartsAlignsGoesAutonomousAttitudeMatchesTheTruthAndSigtermStopsTheTables) {
  // GIVEN the paper scenario on the emulated rig, attitude at 10 Hz of the run's time
  const std::string config = emulated_config(paper_run_edits());
  const daemon::DaemonConfig c = daemon::load_daemon_config(config);
  // WHEN a subscriber listens and the daemon runs (from the subscriber's match on)
  ASSERT_NO_FATAL_FAILURE(run_for_attitudes(config, 400));
  // THEN both tables homed on their encoder index and run the law
  EXPECT_TRUE(daemon_logged("table_a: index found, running the law", 30.0)) << daemon_log();
  EXPECT_TRUE(daemon_logged("table_b: index found, running the law", 30.0)) << daemon_log();
  // AND twinspinctl status names the backend
  std::string out, err;
  ASSERT_EQ(ctl(config, "status", out, err), 0) << err;
  EXPECT_NE(out.find("backend    emulated rig (real-time scheduling not requested)"), std::string::npos) << out;
  // WHEN SIGTERM arrives while a subscriber watches the health: the tables stopped
  // (confirmed by the controllers) and the last Health says so
  ASSERT_NO_FATAL_FAILURE(expect_sigterm_stops_the_tables(config));

  // AND the attitude went through alignment to autonomous and matches the scenario's truth
  const daemon::SimulatedMotion truth(c.sim.options);
  const auto lines = lines_of(slurp(path("echo.out")));
  ASSERT_EQ(lines.size(), 400u);
  EXPECT_EQ(json_text(lines.front(), "mode"), "alignment") << lines.front();
  const auto e = twinspin::testing::autonomous_errors(lines, [&](double t) { return truth.attitude(t); });
  EXPECT_GT(e.checked, 100u);
  EXPECT_LT(e.tilt, 0.5 * kDeg);
  EXPECT_LT(e.heading, 1.0 * kDeg);
  std::printf("emulated rig: %zu autonomous attitudes, worst tilt error %.4f deg, heading %.4f deg\n", e.checked,
              e.tilt / kDeg, e.heading / kDeg);
}

TEST_F(DaemonEmulatedRig, AnEncoderCalibrationRunTurnsTheEmulatedTablesAndFinishes) {
  // GIVEN a still vehicle on the emulated rig
  const std::string config = emulated_config({{"sim.duration_s", "100000"}, {"sim.scenario", "still"}});
  start_daemon(config);
  ASSERT_TRUE(daemon_ready(60.0)) << daemon_log();
  // (a calibration run is refused while aligning: it waits for the autonomous mode)
  std::string out, err;
  ASSERT_TRUE(eventually(60.0,
                         [&] {
                           ctl(config, "echo attitude --json --count 1", out, err);
                           return json_text(out, "mode") == "autonomous";
                         }))
      << out << err;
  // WHEN a calibration run of 60 s at 36 deg/s (6 revolutions) is asked for and waited on
  const int rc = ctl(config, "--timeout 120 calibrate encoders --duration-s 60 --rate-dps 36 --wait", out, err);
  // THEN it finishes; the table controllers took the constant rate and the modulation again
  EXPECT_EQ(rc, 0) << out << err << daemon_log();
  EXPECT_NE(daemon_log().find("table law: constant rate 36 deg/s"), std::string::npos) << daemon_log();
  EXPECT_TRUE(daemon_logged("table law: modulation", 30.0)) << daemon_log();
  // ... and the tables run without a stall: waited for in the status (its Health comes at
  // 1 Hz and may predate the return to the modulation; a stall counted stays counted)
  EXPECT_TRUE(eventually(30.0,
                         [&] {
                           return ctl(config, "status", out, err) == 0 &&
                                  out.find("tables ok (none, 0 stalls") != std::string::npos;
                         }))
      << out << err << daemon_log();
  EXPECT_EQ(daemon_.stop(30.0), 0) << daemon_log();
}

TEST_F(DaemonEmulatedRig, NamedFaultsShowInHealthTheAttitudeKeepsPublishingAndEachRecovers) {
  // GIVEN 130 s of the paper scenario with a fault schedule on the run's time, at 4x real
  // time (Health comes at 10 Hz of the wall clock: 2.5 per second of the run, or more
  // when a busy machine holds the daemon back)
  const std::string config = emulated_config(
      {{"sim.time_scale", "4"},
       {"sim.duration_s", "130"},
       {"sim.still_s", "30"},
       {"publish.health_hz", "10"},
       {"publish.attitude_hz", "20"},
       {"publish.samples", "false"},
       {"rig.stall_retry_s", "5"},
       {"emulated.faults",
        "[{name: imu_a_nack, from_s: 40, to_s: 50}, {name: imu_b_fifo_overflow, from_s: 60, to_s: 62}, {name: "
        "table_a_jammed, from_s: 70, to_s: 72}, {name: encoder_b_drops, from_s: 85, to_s: 100}]"},
       {"publish.start_after_readers", "2"}});
  twinspin::testing::Child health = echo(config, "health", "health");
  twinspin::testing::Child attitude = echo(config, "attitude", "attitude");
  // WHEN the daemon runs to the end of its data
  start_daemon(config);
  ASSERT_EQ(daemon_.wait(240.0), 0) << daemon_log();
  for (const char* name : {"attitude", "health"}) {
    EXPECT_TRUE(eventually(30.0,
                           [&] {
                             const auto lines = lines_of(slurp(path(std::string(name) + ".out")));
                             return !lines.empty() && json_value(lines.back(), "t") > 129.0;
                           }))
        << name << ": " << slurp(path(std::string(name) + ".err"));
  }
  attitude.stop(10.0);
  health.stop(10.0);
  const std::string log = daemon_log();
  for (const char* f : {"imu_a_nack", "imu_b_fifo_overflow", "table_a_jammed", "encoder_b_drops"})
    EXPECT_NE(log.find(fmt::format("emulated fault {} on", f)), std::string::npos) << f << "\n" << log;

  // THEN the attitude kept coming at its rate (20 Hz) through every fault
  std::size_t per_window[4] = {};
  for (const auto& line : lines_of(slurp(path("attitude.out")))) {
    const double t = json_value(line, "t");
    const double from[4] = {40, 60, 70, 85}, to[4] = {50, 62, 72, 100};
    for (int i = 0; i < 4; ++i) per_window[i] += t > from[i] && t < to[i] ? 1 : 0;
  }
  EXPECT_GT(per_window[0], 190u);
  EXPECT_GT(per_window[1], 36u);
  EXPECT_GT(per_window[2], 36u);
  EXPECT_GT(per_window[3], 290u);

  // AND Health showed each fault and the recovery after it
  bool a_lost = false, a_ok_after = false, b_ok_after = false, motor_stalled = false, motor_ok_after = false;
  double b_overflows_before = -1, b_overflows_after = -1, a_lost_events = 0, stalls = 0;
  double lost_counts_before = -1, lost_counts_in = -1, lost_counts_end = -1, lost_counts_later = -1;
  bool enc_b_degraded = false, enc_b_ok_after = false;
  double earth_rate_used = 0, gravity_used = 0, invalid_samples = 0;
  for (const auto& line : lines_of(slurp(path("health.out")))) {
    const double t = json_value(line, "t");
    const std::string imu_a = section(line, "imu_a"), imu_b = section(line, "imu_b");
    const std::string motor = section(line, "motor"), enc_b = section(line, "encoder_b");
    if (t > 42 && t < 50) a_lost = a_lost || json_text(imu_a, "state") == "lost";
    if (t > 55 && t < 60) a_ok_after = a_ok_after || json_text(imu_a, "state") == "ok";
    a_lost_events = std::max(a_lost_events, json_value(imu_a, "lost_events"));
    if (t < 59.5) b_overflows_before = json_value(imu_b, "fifo_overflows");
    if (t > 64 && t < 70) {
      b_overflows_after = json_value(imu_b, "fifo_overflows");
      b_ok_after = b_ok_after || json_text(imu_b, "state") == "ok";
    }
    if (t > 70 && t < 77) {
      motor_stalled =
          motor_stalled || (json_text(motor, "state") == "degraded" && json_text(motor, "failure") == "stalled");
    }
    if (t > 80 && t < 85) motor_ok_after = motor_ok_after || json_text(motor, "state") == "ok";
    stalls = std::max(stalls, json_value(motor, "stalls"));
    if (t < 84.5) lost_counts_before = json_value(enc_b, "lost_counts");
    if (t > 95 && t < 100) lost_counts_in = json_value(enc_b, "lost_counts");
    if (t > 105 && t < 106) lost_counts_end = json_value(enc_b, "lost_counts");
    if (t > 128) lost_counts_later = json_value(enc_b, "lost_counts");
    if (t > 85 && t < 110) enc_b_degraded = enc_b_degraded || json_text(enc_b, "state") == "degraded";
    if (t > 122) enc_b_ok_after = enc_b_ok_after || json_text(enc_b, "state") == "ok";
    const std::string est = section(line, "estimator");
    earth_rate_used = std::max(earth_rate_used, json_value(est, "earth_rate_used"));
    gravity_used = std::max(gravity_used, json_value(est, "gravity_used"));
    invalid_samples = std::max(invalid_samples, json_value(est, "invalid_samples"));
  }
  // IMU A NACKs: lost, then re-initialised and ok again
  EXPECT_TRUE(a_lost);
  EXPECT_GE(a_lost_events, 1.0);
  EXPECT_TRUE(a_ok_after);
  // IMU B's FIFO overflowed (counted) and B is ok again
  EXPECT_GT(b_overflows_after, b_overflows_before);
  EXPECT_TRUE(b_ok_after);
  // table A jammed: stalled (motor degraded, failure stalled), started again after the jam
  EXPECT_TRUE(motor_stalled);
  EXPECT_GE(stalls, 1.0);
  EXPECT_TRUE(motor_ok_after);
  // encoder B's dropped edges: counts lost at the index pulses, none once the drops end
  EXPECT_EQ(lost_counts_before, 0.0);
  EXPECT_GT(lost_counts_in, 0.0);
  EXPECT_EQ(lost_counts_later, lost_counts_end);
  // ... shown as encoder B degraded while counts were being lost, ok again after
  EXPECT_TRUE(enc_b_degraded);
  EXPECT_TRUE(enc_b_ok_after);
  // AND the estimator's own counters are in Health: the Earth-rate updates of the still
  // start, the tilt updates, and IMU A's flagged samples while it NACKed
  EXPECT_GT(earth_rate_used, 0.0);
  EXPECT_GT(gravity_used, 0.0);
  EXPECT_GT(invalid_samples, 0.0);
}

TEST_F(DaemonEmulatedRig, OnAMachineWithoutTheRigTheRigConfigFailsToStartNamingTheDevice) {
  if (std::filesystem::exists("/dev/i2c-1")) GTEST_SKIP() << "this machine has /dev/i2c-1";
  // GIVEN the rig's backends (sensors and motor: hardware) with the test's ids
  const std::string config = emulated_config({{"sensors.backend", "hardware"}, {"motor.backend", "hardware"}});
  // WHEN twinspind starts on it
  start_daemon(config);
  // THEN it exits 1 (not a configuration error) naming the bus and what to do
  EXPECT_EQ(daemon_.wait(60.0), 1) << daemon_log();
  EXPECT_NE(daemon_log().find("cannot open I2C bus /dev/i2c-1"), std::string::npos) << daemon_log();
  EXPECT_NE(daemon_log().find("load i2c-dev and enable the bus"), std::string::npos) << daemon_log();
}
