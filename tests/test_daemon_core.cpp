// The fusion thread's core on the simulator backend, without threads or DDS: the virtual
// clock gives the same outputs as a paced run; an IMU dropout keeps the attitude coming,
// shows in health and the filter resumes; a commanded re-alignment restarts levelling;
// stopped tables hold their angles.
#include <vector>

#include <gtest/gtest.h>

#include "daemon/config.h"
#include "daemon/embedded_config.h"
#include "daemon/fusion_core.h"
#include "daemon/replay_backend.h"
#include "daemon/sim_backend.h"
#include "sensors/csv/samples_csv.h"

using namespace twinspin;
using namespace twinspin::daemon;

namespace {

struct Recorder final : Outputs {
  std::vector<twinspin_bus_Attitude> attitudes;
  std::vector<twinspin_bus_ErrorEstimates> errors;
  std::size_t samples = 0;
  void attitude(const twinspin_bus_Attitude& a) override { attitudes.push_back(a); }
  void estimates(const twinspin_bus_ErrorEstimates& e) override { errors.push_back(e); }
  void sample(const twinspin_bus_SyncedSample& /*s*/) override { ++samples; }
};

DaemonConfig sim_config(double duration_s, double time_scale) {
  DaemonConfig c = parse_daemon_config(kEmbeddedConfig, "embedded");
  c.sim.options.duration = duration_s;
  c.sim.options.profile.still_duration = 20.0;
  c.sim.time_scale = time_scale;
  return c;
}

ModeOptions modes(const DaemonConfig& c) {
  ModeOptions m;
  m.default_heading = c.estimator.initial_heading;
  return m;
}

/// Runs the whole simulation through a core; `each` sees the core after every sample.
template <class F>
void run_sim(const DaemonConfig& c, Recorder& rec, F&& each) {
  auto rig = std::make_shared<SimRig>(c.sim);
  SimSensors sensors(rig);
  FusionCore core(c.estimator, c.publish, modes(c), rec);
  SyncedSample s;
  std::int64_t stamp = 0;
  while (sensors.read(s, stamp)) {
    core.on_sample(s, stamp);
    each(core, s);
  }
}

}  // namespace

TEST(DaemonCore, VirtualClockGivesTheSameOutputsAsAPacedRun) {
  Recorder fast, paced;
  run_sim(sim_config(30.0, 0.0), fast, [](auto&, auto&) {});
  run_sim(sim_config(30.0, 60.0), paced, [](auto&, auto&) {});  // 0.5 s of wall time
  ASSERT_EQ(fast.attitudes.size(), paced.attitudes.size());
  ASSERT_EQ(fast.attitudes.size(), 3000u);  // 100 Hz of 30 s
  ASSERT_EQ(fast.errors.size(), 301u);      // 10 Hz, from t = 0.01 s (slot 0) to 30 s
  for (std::size_t i = 0; i < fast.attitudes.size(); ++i) {
    for (int k = 0; k < 4; ++k) ASSERT_EQ(fast.attitudes[i].q_b_n[k], paced.attitudes[i].q_b_n[k]) << i;
  }
  for (std::size_t i = 0; i < fast.errors.size(); ++i)
    for (int k = 0; k < 27; ++k) ASSERT_EQ(fast.errors[i].x[k], paced.errors[i].x[k]) << i;
  EXPECT_EQ(fast.attitudes.front().mode, twinspin_bus_MODE_ALIGNMENT);
  EXPECT_EQ(fast.attitudes.back().mode, twinspin_bus_MODE_AUTONOMOUS);
}

TEST(DaemonCore, ImuADropoutKeepsTheAttitudeShowsInHealthAndTheFilterResumes) {
  // GIVEN IMU A missing from 60 s to 70 s
  DaemonConfig c = sim_config(100.0, 0.0);
  c.sim.dropouts.push_back({'a', 60.0, 10.0});
  Recorder rec;
  std::uint64_t steps_at_60 = 0, steps_at_70 = 0, steps_end = 0;
  std::uint8_t state_at_65 = 255, state_at_95 = 255;
  run_sim(c, rec, [&](const FusionCore& core, const SyncedSample& s) {
    const auto k = static_cast<long>(std::lround(s.t * 100.0));
    if (k == 6000) steps_at_60 = core.pseudo_updates();
    if (k == 6500) state_at_65 = core.imu('a').state;
    if (k == 7000) steps_at_70 = core.pseudo_updates();
    if (k == 9500) state_at_95 = core.imu('a').state;
    steps_end = core.pseudo_updates();
  });
  // THEN the attitude comes at 100 Hz throughout, from IMU B alone in the gap
  ASSERT_EQ(rec.attitudes.size(), 10000u);
  for (std::size_t i = 6000; i < 7000; ++i) {
    ASSERT_TRUE(std::isfinite(rec.attitudes[i].q_b_n[0])) << i;
    EXPECT_LT(std::abs(rec.attitudes[i].euler_rad[1]), 20.0 * kDeg) << i;  // paper profile: +-15 deg pitch
  }
  // AND health shows IMU A lost in the gap and fine after it
  EXPECT_EQ(state_at_65, twinspin_bus_DEVICE_LOST);
  EXPECT_EQ(state_at_95, twinspin_bus_DEVICE_OK);
  // AND the filter skips its pseudo-measurement in the gap and resumes it after
  EXPECT_LT(steps_at_70 - steps_at_60, 100u);
  EXPECT_GT(steps_end - steps_at_70, 2500u);
}

TEST(DaemonCore, CommandedAlignmentRestartsLevellingWithTheHeading) {
  DaemonConfig c = sim_config(40.0, 0.0);
  c.sim.options.profile.kind = sim::ProfileKind::kStill;
  Recorder rec;
  bool sent = false;
  CommandResult result;
  run_sim(c, rec, [&](FusionCore& core, const SyncedSample& s) {
    if (!sent && s.t >= 15.0) {
      result = core.command({"mode.alignment", true, 30.0 * kDeg}, 0);
      sent = true;
    }
  });
  ASSERT_TRUE(result.accepted) << result.reason;
  // 0-10 s levelling, 10-15 s autonomous, 15-25 s levelling again, then autonomous at 30 deg.
  EXPECT_EQ(rec.attitudes[1200].mode, twinspin_bus_MODE_AUTONOMOUS);
  EXPECT_EQ(rec.attitudes[2000].mode, twinspin_bus_MODE_ALIGNMENT);
  EXPECT_EQ(rec.attitudes.back().mode, twinspin_bus_MODE_AUTONOMOUS);
  EXPECT_NEAR(rec.attitudes[2000].euler_rad[0], 30.0 * kDeg, 1e-9);
}

TEST(SimBackend, StoppedTablesHoldTheirAnglesAndRestartFromThere) {
  DaemonConfig c = sim_config(10.0, 0.0);
  c.sim.options.errors_enabled = false;
  auto rig = std::make_shared<SimRig>(c.sim);
  SimSensors sensors(rig);
  SimMotor motor(rig);
  SyncedSample s;
  std::int64_t stamp = 0;
  for (int i = 0; i < 300; ++i) ASSERT_TRUE(sensors.read(s, stamp));
  motor.set_running(false);
  ASSERT_TRUE(sensors.read(s, stamp));
  EXPECT_FALSE(motor.running());
  const double held_a = s.enc_a, held_b = s.enc_b;
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(sensors.read(s, stamp));
    EXPECT_EQ(s.enc_a, held_a);
    EXPECT_EQ(s.enc_b, held_b);
  }
  motor.set_running(true);
  ASSERT_TRUE(sensors.read(s, stamp));
  EXPECT_TRUE(motor.running());
  EXPECT_NEAR(s.enc_a, held_a, 0.01);  // continuous: a few counts from the held angle
  ASSERT_TRUE(sensors.read(s, stamp));
  EXPECT_NE(s.enc_a, held_a);
}

TEST(ReplayBackend, ASamplesFileGivesTheSameOutputsAsTheSimulatorThatWroteIt) {
  const DaemonConfig c = sim_config(20.0, 0.0);
  const std::string file = ::testing::TempDir() + "replay_backend_" + std::to_string(::getpid()) + ".samples.csv";
  {
    sim::RigSimulator rig(c.sim.options);
    csv::SamplesWriter w(file);
    SyncedSample s;
    TruthRow truth;
    while (rig.next(s, truth)) w.write(s);
    w.close();
  }
  Recorder from_sim, from_file;
  run_sim(c, from_sim, [](auto&, auto&) {});
  ReplaySensors replay({file, 0.0});
  FusionCore core(c.estimator, c.publish, modes(c), from_file);
  SyncedSample s;
  std::int64_t stamp = 0;
  while (replay.read(s, stamp)) core.on_sample(s, stamp);
  std::remove(file.c_str());
  ASSERT_EQ(from_file.attitudes.size(), from_sim.attitudes.size());
  for (std::size_t i = 0; i < from_sim.attitudes.size(); ++i)
    for (int k = 0; k < 4; ++k) ASSERT_EQ(from_file.attitudes[i].q_b_n[k], from_sim.attitudes[i].q_b_n[k]) << i;
}
