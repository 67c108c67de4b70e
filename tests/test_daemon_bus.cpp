// twinspind end to end over DDS, as separate processes: RouDi, the daemon on the
// simulator, twinspinctl as the command client and as the subscriber (the command domain
// with DDS Security, as shipped; test_daemon_bus_security tests what that keeps out).
//   * with RouDi: every data topic really uses shared memory and the command topics do
//     not (dds_is_shared_memory_available on the daemon's and a subscriber's entities);
//     the attitude a subscriber reads matches the simulator's truth (virtual clock); a
//     recorder started before a 500 Hz run on shared memory has it from its first sample,
//     and the sensor thread published samples' attitude itself (FusionThread::publish_first);
//   * without RouDi: the daemon is up on UDP within seconds; modes switch and refused
//     commands are answered with their reasons; SIGTERM stops the tables and exits 0.
#include <atomic>
#include <regex>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "daemon/backends.h"
#include "daemon/bus/domains.h"
#include "daemon/config.h"
#include "sensors/sim/rig_simulator.h"
#include "tests/support/daemon_runner.h"

using namespace twinspin;
using twinspin::testing::eventually;
using twinspin::testing::json_text;
using twinspin::testing::lines_of;
using twinspin::testing::slurp;

namespace {

/// Sends one raw Command (what a buggy client could send) and returns the reply's reason
/// ("" when no reply came); accepted in `accepted`.
std::string raw_command(const bus::BusOptions& o, const std::string& client, const std::string& name, bool& accepted) {
  bus::CommandDomain cmd(o, o.security.ctl);
  bus::Writer<twinspin_bus_Command> w(cmd.participant(), cmd.command(), bus::kCommandQos);
  bus::Reader<twinspin_bus_CommandReply> r(cmd.participant(), cmd.reply(), bus::kCommandQos);
  // Commands and replies are transient-local: matched on this side is enough.
  if (!eventually(30.0, [&] { return w.matched() > 0 && r.matched() > 0; })) return "";
  twinspin_bus_Command c{};
  c.request_id = 4242;
  c.client = const_cast<char*>(client.c_str());  // NOLINT(cppcoreguidelines-pro-type-const-cast): C type
  c.name = const_cast<char*>(name.c_str());      // NOLINT(cppcoreguidelines-pro-type-const-cast): C type
  w.write(c);
  std::string reason;
  eventually(30.0, [&] {
    r.take([&](const twinspin_bus_CommandReply& rep) {
      // Replies are transient-local: an earlier command's reply to the same id may come first.
      if (rep.request_id != 4242 || rep.client == nullptr || client != rep.client) return;
      accepted = rep.accepted;
      reason = rep.reason != nullptr ? rep.reason : "(null)";
    });
    return !reason.empty();
  });
  return reason;
}

}  // namespace

class DaemonBus : public twinspin::testing::DaemonTest {};

TEST_F(DaemonBus, ARecorderOfARunOnSharedMemoryHasItFromItsFirstSample) {
  ASSERT_NO_FATAL_FAILURE(start_roudi());
  // GIVEN the daemon on shared memory, 500 Hz in real time, its sensors held until the
  // recorder's three readers matched
  const std::string config = write_config(recorded_run_edits("on"));
  start_daemon(config);
  ASSERT_TRUE(daemon_logged("reader(s) of the data topics", 30.0)) << daemon_log();
  EXPECT_NE(daemon_log().find(prefix_ + "samples: shm"), std::string::npos) << daemon_log();
  // WHEN 3 s of it are recorded
  std::string out, err;
  ASSERT_EQ(ctl(config, "--timeout 60 record -o '" + path("run") + "' --duration 3", out, err), 0) << out << err;
  // THEN from the run's first sample (seq 0), none lost: the recorder reads over UDP, where
  // the writer resends what it missed while the two sides matched (over shared memory a
  // subscriber connected late by RouDi misses the first samples)
  EXPECT_NE(out.find("seq 0)"), std::string::npos) << out;
  EXPECT_NE(out.find("no sample lost"), std::string::npos) << out;
  EXPECT_EQ(daemon_.stop(30.0), 0) << daemon_log();
  // ... and in real time the sensor thread integrated and published samples itself (the
  // fusion thread idle between samples), the fusion thread the others: all were counted
  const std::string log = daemon_log();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(log, m, std::regex("publish first: ([0-9]+) of ([0-9]+) samples"))) << log;
  const std::uint64_t early = std::stoull(m[1]), samples = std::stoull(m[2]);
  EXPECT_GT(early, 0U) << log;
  EXPECT_LE(early, samples) << log;
  EXPECT_GE(samples, 1500U) << log;  // the 3 s recorded at 500 Hz
}

TEST_F(DaemonBus, SharedMemoryForDataCommandsOverUdpAndAttitudeMatchesTheTruth) {
  ASSERT_NO_FATAL_FAILURE(start_roudi());
  // GIVEN the paper scenario on a virtual clock, attitude at 10 Hz of simulated time
  const std::string config = write_config(paper_run_edits());
  const daemon::DaemonConfig c = daemon::load_daemon_config(config);

  // WHEN a subscriber process listens and the daemon runs (its sensors start once the
  // subscriber's reader is matched)
  ASSERT_NO_FATAL_FAILURE(run_for_attitudes(config, 400));

  // THEN the daemon's writers are on shared memory, its command entities are not
  const std::string log = daemon_log();
  for (const char* topic : {"attitude", "estimates", "health", "samples", "gnss"})
    EXPECT_NE(log.find(prefix_ + topic + ": shm"), std::string::npos) << topic << "\n" << log;
  EXPECT_NE(
      log.find(prefix_ + "command: udp, " + prefix_ + "command_reply: udp, " + prefix_ + "gnss_fix: udp (reader)"),
      std::string::npos)
      << log;
  // AND so are a subscriber's readers (another process: this one must not be a RouDi
  // client, RouDi SIGTERMs its clients when it stops)
  std::string out, err;
  ASSERT_EQ(ctl(config, "status", out, err), 0) << err;
  for (const char* topic : {"attitude", "estimates", "health"})
    EXPECT_NE(out.find(prefix_ + topic + ": shm"), std::string::npos) << topic << "\n" << out;
  EXPECT_NE(out.find("over shared memory"), std::string::npos) << out;

  EXPECT_EQ(daemon_.stop(10.0), 0) << daemon_log();

  // AND the attitude read by the other process matches the simulator's truth
  const auto lines = lines_of(slurp(path("echo.out")));
  ASSERT_EQ(lines.size(), 400u);
  sim::RigSimulator rig(c.sim.options);
  SyncedSample s;
  TruthRow truth;
  double last_seq = -1;
  for (const auto& line : lines) {
    const double seq = twinspin::testing::json_value(line, "seq");
    EXPECT_GT(seq, last_seq);
    last_seq = seq;
  }
  const auto e = twinspin::testing::autonomous_errors(lines, [&](double t) {
    const auto k = static_cast<std::size_t>(std::lround(t * c.sim.options.rate_hz));
    while (rig.samples_done() < k && rig.next(s, truth)) {
    }
    EXPECT_NEAR(truth.t, t, 1e-9);
    return truth.euler;
  });
  EXPECT_GT(e.checked, 100u);
  EXPECT_LT(e.tilt, 0.5 * kDeg);
  EXPECT_LT(e.heading, 1.0 * kDeg);
}

TEST_F(DaemonBus, WithoutRoudiOnUdpModesSwitchRefusalsAreAnsweredAndSigtermStopsTheTables) {
  ASSERT_FALSE(bus::roudi_running()) << "a RouDi runs on this machine: this test needs none";
  // GIVEN a still vehicle at 5x real time, the alignment ending only on command (every
  // refusal below is then a state of the daemon, not a moment of the clock; the refusals
  // of a moving vehicle are checked in process, DaemonModes in test_daemon_core), fixes
  // accepted up to 30 s old by the mode switch and by the estimator (a busy machine may hold
  // up the program that writes them: at 5x real time the estimator's default 2 s of sample
  // time are 0.4 s of wall time, which a loaded ASan run exceeded)
  const std::string config = write_config({{"sim.time_scale", "5"},
                                           {"sim.duration_s", "5000"},
                                           {"sim.scenario", "still"},
                                           {"sim.gnss_rate_hz", "0"},
                                           {"gnss.source", "bus"},
                                           {"modes.gnss_timeout_s", "30"},
                                           {"estimator.gnss.timeout_s", "30"},
                                           {"estimator.alignment.finish", "command"}});
  const daemon::DaemonConfig c = daemon::load_daemon_config(config);
  start_daemon(config);
  // THEN it is up on UDP with a warning, well before the 60 s that Cyclone would block
  // for with shared memory on and no RouDi
  ASSERT_TRUE(daemon_ready(30.0)) << daemon_log();
  EXPECT_NE(daemon_log().find("RouDi is not running"), std::string::npos) << daemon_log();
  EXPECT_NE(daemon_log().find(prefix_ + "attitude: udp"), std::string::npos) << daemon_log();

  std::string out, err;
  // The published attitude's mode becomes `mode` within timeout_s.
  auto attitude_mode_becomes = [&](const char* mode, double timeout_s) {
    return eventually(timeout_s, [&] {
      ctl(config, "echo attitude --json --count 1", out, err);
      return json_text(out, "mode") == mode;
    });
  };
  // WHEN GNSS-aided is asked for during the alignment: refused with the reason
  EXPECT_EQ(ctl(config, "mode gnss-aided", out, err), 1) << out << err;
  EXPECT_NE(err.find("refused: alignment not finished"), std::string::npos) << err;
  // The alignment ends on command once the levelling time is in: autonomous
  ASSERT_TRUE(eventually(60.0, [&] { return ctl(config, "mode autonomous", out, err) == 0; })) << out << err;
  ASSERT_TRUE(attitude_mode_becomes("autonomous", 30.0)) << out << err;
  EXPECT_EQ(ctl(config, "mode autonomous", out, err), 0) << out << err;
  EXPECT_NE(out.find("already autonomous"), std::string::npos) << out;
  EXPECT_EQ(ctl(config, "mode gnss-aided", out, err), 1);
  EXPECT_NE(err.find("no GNSS fix"), std::string::npos) << err;

  // WHEN fixes arrive from another program: GNSS-aided is accepted, and left again
  {
    std::atomic<bool> stop{false};
    std::thread gnss([&] {
      // On the secured command domain, as make-dds-certs.sh's `gnss` identity.
      const bus::CommandDomain d(c.dds, twinspin::testing::gnss_identity(path("dds-certs")));
      bus::Writer<twinspin_bus_GnssFix> w(d.participant(), d.gnss(), bus::kStreamQos);
      while (!stop.load()) {
        twinspin_bus_GnssFix f{};
        f.stamp_ns = daemon::monotonic_ns();  // the rig is still: zero velocity
        f.latitude_rad = c.estimator.latitude;
        f.sigma_velocity_mps = 0.1;
        f.sigma_position_m = 2.0;
        w.write(f);
        std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the fixes' rate (20 Hz), not a wait
      }
    });
    const bool accepted = eventually(60.0, [&] { return ctl(config, "mode gnss-aided", out, err) == 0; });
    EXPECT_TRUE(accepted) << out << err;
    EXPECT_NE(out.find("the fixes go to the estimator"), std::string::npos) << out;
    // ... the estimator fuses them (the published mode is its own) ...
    EXPECT_TRUE(attitude_mode_becomes("gnss_aided", 30.0)) << out << err;
    EXPECT_EQ(ctl(config, "mode autonomous", out, err), 0) << out << err;
    EXPECT_NE(out.find("left gnss_aided"), std::string::npos) << out << daemon_log();
    stop.store(true);
    gnss.join();
  }

  // Unknown and malformed commands are refused and answered; the daemon lives on
  bool accepted = true;
  EXPECT_NE(raw_command(c.dds, "test", "mode.warp_drive", accepted).find("unknown command 'mode.warp_drive'"),
            std::string::npos);
  EXPECT_FALSE(accepted);
  accepted = true;
  EXPECT_NE(raw_command(c.dds, "", "mode.autonomous", accepted).find("malformed"), std::string::npos);
  EXPECT_FALSE(accepted);

  // Re-alignment while still is accepted: the attitude levels again, and ends on command
  EXPECT_EQ(ctl(config, "mode alignment --heading-deg 0", out, err), 0) << out << err;
  EXPECT_TRUE(attitude_mode_becomes("alignment", 30.0)) << out << err;
  ASSERT_TRUE(eventually(60.0, [&] { return ctl(config, "mode autonomous", out, err) == 0; })) << out << err;

  // SIGHUP reopens the log with the file's level
  ASSERT_EQ(::kill(daemon_.pid(), SIGHUP), 0);
  EXPECT_TRUE(daemon_logged("SIGHUP: log reopened, level info", 30.0)) << daemon_log();

  // WHEN SIGTERM arrives while a subscriber watches the health: the tables stop, the
  // daemon exits 0 and its last Health says so
  ASSERT_NO_FATAL_FAILURE(expect_sigterm_stops_the_tables(config));

  // AND without a daemon twinspinctl gives up with exit code 2
  EXPECT_EQ(ctl(config, "--timeout 1 mode autonomous", out, err), 2);
  EXPECT_NE(err.find("no twinspind"), std::string::npos) << err;
}

TEST_F(DaemonBus, ImuADropoutOnTheBusAttitudeContinuesHealthShowsItFilterResumes) {
  ASSERT_FALSE(bus::roudi_running()) << "a RouDi runs on this machine: this test needs none";
  // GIVEN IMU A missing from 15 s to 25 s of simulated time, 35 s of data at 5x real time,
  // Health at 10 Hz, and the sensors held until both subscribers below are matched
  const std::string config = write_config({{"sim.time_scale", "5"},
                                           {"sim.duration_s", "35"},
                                           {"sim.dropouts", "[{imu: a, from_s: 15, duration_s: 10}]"},
                                           {"publish.health_hz", "10"},
                                           {"publish.attitude_hz", "20"},
                                           {"publish.start_after_readers", "2"}});
  twinspin::testing::Child health = echo(config, "health", "health");
  twinspin::testing::Child attitude = echo(config, "attitude", "attitude");
  // WHEN the daemon runs to the end of its data
  start_daemon(config);
  ASSERT_EQ(daemon_.wait(180.0), 0) << daemon_log();
  // (the last attitude is at 34.95 s, the last Health written at shutdown: the subscribers
  // end once they have arrived)
  for (const char* name : {"attitude", "health"}) {
    EXPECT_TRUE(eventually(30.0,
                           [&] {
                             const auto lines = lines_of(slurp(path(std::string(name) + ".out")));
                             return !lines.empty() && twinspin::testing::json_value(lines.back(), "t") > 34.9;
                           }))
        << name << ": " << slurp(path(std::string(name) + ".err"));
  }
  attitude.stop(10.0);
  health.stop(10.0);
  // THEN the attitude kept coming through the gap at its rate (20 Hz: 200 in 10 s)
  std::size_t in_gap = 0;
  for (const auto& line : lines_of(slurp(path("attitude.out")))) {
    const double t = twinspin::testing::json_value(line, "t");
    if (t > 15.0 && t < 25.0) ++in_gap;
  }
  EXPECT_GT(in_gap, 190u);
  // AND Health showed IMU A lost in the gap, ok after it, with the pseudo-measurement
  // updates stalled in the gap and growing again after it
  double pseudo_in_gap_first = -1, pseudo_in_gap_last = -1, pseudo_after = -1, pseudo_end = -1;
  bool lost = false, ok_after = false;
  for (const auto& line : lines_of(slurp(path("health.out")))) {
    const double t = twinspin::testing::json_value(line, "t");
    const double pseudo = twinspin::testing::json_value(line, "pseudo_updates");
    const std::string imu_a = line.substr(line.find("\"imu_a\""), 40);
    if (t > 16.0 && t < 24.5) {
      lost = lost || imu_a.find("\"lost\"") != std::string::npos;
      if (pseudo_in_gap_first < 0) pseudo_in_gap_first = pseudo;
      pseudo_in_gap_last = pseudo;
    }
    if (t > 27.0) {
      ok_after = ok_after || imu_a.find("\"ok\"") != std::string::npos;
      if (pseudo_after < 0) pseudo_after = pseudo;
      pseudo_end = pseudo;
    }
  }
  EXPECT_TRUE(lost);
  EXPECT_TRUE(ok_after);
  EXPECT_LT(pseudo_in_gap_last - pseudo_in_gap_first, 50.0);
  EXPECT_GT(pseudo_end - pseudo_after, 500.0);
}
