// twinspind with gnss.source: gpsd against a real gpsd, fed by gpsfake (tests/support/
// gpsfake.h) from NMEA logs: written from the simulator's GNSS track (tests/support/
// nmea_log.h), or a real receiver's (tests/data/gnss, from gpsd's regression logs).
//   * the fixes reach the estimator (GNSS-aided mode on a still rig), Health shows the
//     source, the fix mode and the satellites; gpsd restarted mid-run: the client
//     reconnects and the fixes come again;
//   * garbage sentences, a fix too fast to be true and epochs without a fix: counted, the
//     daemon runs on and takes the good fixes around them;
//   * a real receiver's log (a boat, with depth and wind sentences): its fixes are valid.
// The logs are dated far from the wall clock: every fix is placed at its receive time minus
// gnss.gpsd.latency_s (Health receive_time), so the runs do not depend on the date.
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "daemon/bus/json.h"
#include "daemon/config.h"
#include "fusion/units.h"
#include "sensors/sim/gnss_simulator.h"
#include "sensors/sim/kinematics.h"
#include "tests/support/daemon_runner.h"
#include "tests/support/gpsfake.h"
#include "tests/support/health_watch.h"
#include "tests/support/nmea_log.h"

using namespace twinspin;
using twinspin::testing::eventually;
using twinspin::testing::Gpsfake;
using twinspin::testing::HealthWatch;
using twinspin::testing::nmea_epoch;
using twinspin::testing::nmea_sentence;

namespace {

/// The simulator's receiver on a still rig at the estimator's site: `n` epochs at 5 Hz.
std::vector<GnssFix> still_track(const daemon::DaemonConfig& c, int n) {
  sim::GnssOptions o;
  o.rate_hz = 5.0;
  o.sigma_v = 0.05;
  o.sigma_p = 1.0;
  sim::GnssSimulator rx(o, 7);
  sim::Position p;
  p.lat = c.estimator.latitude;
  p.lon = 30.3 * kDeg;
  p.h = c.estimator.height;
  std::vector<GnssFix> fixes;
  GnssFix f;
  for (int k = 0; static_cast<int>(fixes.size()) < n; ++k) {
    if (rx.sample(k * 0.01, p, Vec3::Zero(), f)) {
      f.t += 12 * 3600.0;  // noon, 2000-01-01
      fixes.push_back(f);
    }
  }
  return fixes;
}

std::vector<std::string> lines_of_track(const std::vector<GnssFix>& fixes) {
  std::vector<std::string> lines;
  for (const GnssFix& f : fixes)
    for (std::string& s : nmea_epoch(f)) lines.push_back(std::move(s));
  return lines;
}

}  // namespace

class DaemonBusGpsd : public twinspin::testing::DaemonTest {
 protected:
  void SetUp() override {
    DaemonTest::SetUp();
    if (!twinspin::testing::gpsfake_installed())
      GTEST_SKIP()
          << "gpsfake or gpsd is not installed (Debian: gpsd gpsd-clients; tools/install-deps.sh installs them)";
  }
  /// config/sim.yaml on UDP, a still rig in real time without the simulated receiver,
  /// the alignment ended on command, the fixes from the gpsd on `port`.
  std::string gpsd_config(int port) {
    return write_config({{"sim.time_scale", "1"},
                         {"sim.scenario", "still"},
                         {"sim.gnss_rate_hz", "0"},
                         {"dds.shared_memory", "off"},
                         {"gnss.source", "gpsd"},
                         {"gnss.gpsd.port", fmt::format("{}", port)},
                         {"gnss.gpsd.reconnect_s", "0.2"},
                         {"estimator.alignment.finish", "command"}});
  }
  /// The site the simulated receiver's track stands at (the estimator's), before gpsd has a port.
  daemon::DaemonConfig site() { return daemon::load_daemon_config(gpsd_config(2947)); }
};

TEST_F(DaemonBusGpsd, FixesReachTheEstimatorAndTheClientReconnectsWhenGpsdRestarts) {
  // GIVEN a gpsd replaying the simulator's track of a still rig (5 fixes/s), and the daemon on it
  twinspin::testing::write_nmea_log(path("track.nmea"), lines_of_track(still_track(site(), 100)));
  Gpsfake gpsd(path("track.nmea"), path("gpsfake"), 0.04);
  ASSERT_TRUE(gpsd.start()) << gpsd.diagnosis();
  const std::string config = gpsd_config(gpsd.port());
  const daemon::DaemonConfig c = daemon::load_daemon_config(config);
  HealthWatch health(c.dds);
  start_daemon(config);
  ASSERT_TRUE(daemon_ready(60.0)) << daemon_log();

  // THEN Health shows the source connected, 3D fixes from 8 satellites, placed at their
  // receive time (the log is dated 2000), valid (unused: gnss_aided not requested yet)
  ASSERT_TRUE(health.until(60.0,
                           [](const twinspin_bus_Health& h) {
                             return h.gnss.connected && h.gnss.unused >= 5 && h.gnss.satellites_used > 0;
                           }))
      << bus::to_json(health.last) << "\n"
      << gpsd.diagnosis() << "\n"
      << daemon_log();
  EXPECT_EQ(health.last.gnss.source, twinspin_bus_GNSS_SOURCE_GPSD);
  EXPECT_EQ(health.last.gnss.fix_mode, twinspin_bus_GNSS_FIX_3D);
  EXPECT_EQ(health.last.gnss.satellites_used, 8u);
  EXPECT_TRUE(health.last.gnss.receive_time);
  EXPECT_EQ(health.last.gnss.connects, 1u);
  EXPECT_EQ(health.last.gnss.invalid + health.last.gnss.refused_future + health.last.gnss.refused_stale +
                health.last.gnss.refused_speed,
            0u);
  EXPECT_NE(daemon_log().find(fmt::format("gpsd: connected to 127.0.0.1:{}", gpsd.port())), std::string::npos)
      << bus::to_json(health.last) << "\n"
      << gpsd.diagnosis() << "\n"
      << daemon_log();

  // WHEN the alignment ends and GNSS-aided is asked for: the estimator uses the fixes
  std::string out, err;
  ASSERT_TRUE(eventually(60.0, [&] { return ctl(config, "mode autonomous", out, err) == 0; })) << out << err;
  ASSERT_TRUE(eventually(60.0, [&] { return ctl(config, "mode gnss-aided", out, err) == 0; })) << out << err;
  ASSERT_TRUE(health.until(60.0, [](const twinspin_bus_Health& h) { return h.gnss.aided && h.gnss.used >= 5; }))
      << bus::to_json(health.last) << "\n"
      << gpsd.diagnosis() << "\n"
      << daemon_log();
  EXPECT_EQ(health.last.mode, twinspin_bus_MODE_GNSS_AIDED);
  EXPECT_EQ(health.last.gnss.rejected_gate, 0u);  // the fixes agree with a still rig

  // WHEN gpsd goes away: Health says so, the daemon runs on (and leaves gnss_aided without fixes)
  ASSERT_TRUE(gpsd.stop()) << "gpsfake's gpsd still listens";
  ASSERT_TRUE(health.until(30.0, [](const twinspin_bus_Health& h) { return !h.gnss.connected; }))
      << bus::to_json(health.last) << "\n"
      << gpsd.diagnosis() << "\n"
      << daemon_log();
  EXPECT_TRUE(daemon_logged("gpsd: connection lost", 30.0)) << daemon_log();
  ASSERT_TRUE(health.until(30.0, [](const twinspin_bus_Health& h) { return !h.gnss.aided; }))
      << bus::to_json(health.last) << "\n"
      << gpsd.diagnosis() << "\n"
      << daemon_log();
  const std::uint64_t received_before = health.last.gnss.received;
  // ... and comes back on the same port: the client reconnects, the fixes come and are fused again
  ASSERT_TRUE(gpsd.start()) << "not again on the same port: " << gpsd.diagnosis();
  ASSERT_TRUE(health.until(60.0,
                           [&](const twinspin_bus_Health& h) {
                             return h.gnss.connected && h.gnss.connects >= 2 && h.gnss.received > received_before + 5;
                           }))
      << bus::to_json(health.last) << "\n"
      << gpsd.diagnosis() << "\n"
      << daemon_log();
  EXPECT_GE(health.last.gnss.connect_failures, 1u) << "gpsd was away for at least one attempt";
  const std::uint64_t used_before = health.last.gnss.used;
  ASSERT_TRUE(eventually(60.0, [&] { return ctl(config, "mode gnss-aided", out, err) == 0; })) << out << err;
  ASSERT_TRUE(
      health.until(60.0, [&](const twinspin_bus_Health& h) { return h.gnss.aided && h.gnss.used > used_before + 5; }))
      << bus::to_json(health.last) << "\n"
      << gpsd.diagnosis() << "\n"
      << daemon_log();
  // AND the daemon exits cleanly
  EXPECT_EQ(daemon_.stop(30.0), 0) << daemon_log();
}

TEST_F(DaemonBusGpsd, GarbageSentencesAndEpochsWithoutAFixAreCountedTheGoodFixesStillCome) {
  // GIVEN the still track with, after every 10th epoch: binary junk, a sentence with a
  // wrong checksum, a truncated one; after the 20th an epoch at 500 kn (its checksum
  // right: gpsd passes it on) and after the 30th an epoch without a fix (RMC void, GSA 1)
  const std::vector<GnssFix> track = still_track(site(), 60);
  std::vector<std::string> lines;
  for (std::size_t i = 0; i < track.size(); ++i) {
    for (std::string& s : nmea_epoch(track[i])) lines.push_back(std::move(s));
    if (i % 10 == 9) {
      lines.emplace_back("\x01\x7f\xfe garbage \xff$$$*,,,");
      lines.emplace_back("$GPRMC,120000.00,A,5956.4000,N,03018.0000,E,9.0,45.0,010100,,,A*00");
      lines.emplace_back("$GPGGA,1200");
    }
    if (i == 20) {
      GnssFix fast = track[i];
      fast.t += 0.1;  // an epoch of its own
      fast.v_n = Vec3(500 * 0.514444, 0.0, 0.0);
      for (std::string& s : nmea_epoch(fast)) lines.push_back(std::move(s));
    }
    if (i == 30) {
      lines.push_back(nmea_sentence("GPRMC,120006.10,V,,,,,,,010100,,,N"));
      lines.push_back(nmea_sentence("GPGGA,120006.10,,,,,0,00,99.9,,M,,M,,"));
      lines.push_back(nmea_sentence("GPGSA,A,1,,,,,,,,,,,,,99.9,99.9,99.9"));
    }
  }
  twinspin::testing::write_nmea_log(path("garbage.nmea"), lines);
  Gpsfake gpsd(path("garbage.nmea"), path("gpsfake"), 0.02);
  ASSERT_TRUE(gpsd.start()) << gpsd.diagnosis();
  const std::string config = gpsd_config(gpsd.port());
  const daemon::DaemonConfig c = daemon::load_daemon_config(config);
  HealthWatch health(c.dds);
  start_daemon(config);
  ASSERT_TRUE(daemon_ready(60.0)) << daemon_log();
  // THEN the fast fix is refused and counted, the epoch without a fix is counted unusable,
  // and the good fixes keep coming (the whole log went through: more than its 60 epochs)
  ASSERT_TRUE(health.until(120.0,
                           [](const twinspin_bus_Health& h) {
                             return h.gnss.refused_speed >= 1 && h.gnss.unusable >= 1 && h.gnss.unused >= 70;
                           }))
      << bus::to_json(health.last) << "\n"
      << gpsd.diagnosis() << "\n"
      << daemon_log();
  EXPECT_EQ(health.last.gnss.invalid, 0u);
  EXPECT_EQ(health.last.gnss.connects, 1u) << "garbage must not cost the connection";
  EXPECT_TRUE(health.last.gnss.connected);
  EXPECT_EQ(daemon_.stop(30.0), 0) << daemon_log();
}

TEST_F(DaemonBusGpsd, ARealReceiversLogGivesValidFixesAndItsOtherSentencesAreSkipped) {
  // GIVEN gpsd replaying a B&G Zeus 9 on a boat (RMC, GGA, GSA, GSV, VTG, depth, wind)
  // (a copy in the test's directory: gpsfake runs as nobody, who may not read the checkout,
  // e.g. a clone in a mktemp -d directory)
  std::filesystem::copy_file(fmt::format("{}/tests/data/gnss/bundg_zeus_9.nmea.log", TWINSPIN_SOURCE_DIR),
                             path("bundg_zeus_9.nmea.log"));
  Gpsfake gpsd(path("bundg_zeus_9.nmea.log"), path("gpsfake"), 0.005);
  ASSERT_TRUE(gpsd.start()) << gpsd.diagnosis();
  const std::string config = gpsd_config(gpsd.port());
  const daemon::DaemonConfig c = daemon::load_daemon_config(config);
  HealthWatch health(c.dds);
  start_daemon(config);
  ASSERT_TRUE(daemon_ready(60.0)) << daemon_log();
  // THEN its fixes are valid: the boat's 5-7 kn pass the checks (counted unused: the rig
  // stands still, gnss_aided is not asked for), from its 12 satellites, 3D
  ASSERT_TRUE(health.until(120.0, [](const twinspin_bus_Health& h) { return h.gnss.unused >= 10; }))
      << bus::to_json(health.last) << "\n"
      << gpsd.diagnosis() << "\n"
      << daemon_log();
  EXPECT_EQ(health.last.gnss.fix_mode, twinspin_bus_GNSS_FIX_3D);
  EXPECT_GT(health.last.gnss.satellites_used, 0u);
  EXPECT_EQ(health.last.gnss.invalid + health.last.gnss.refused_speed + health.last.gnss.refused_future, 0u);
  EXPECT_TRUE(health.last.gnss.receive_time);
  EXPECT_EQ(daemon_.stop(30.0), 0) << daemon_log();
}
