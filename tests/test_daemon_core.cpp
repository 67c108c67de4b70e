// The fusion thread's core on the simulator backend, without threads or DDS: the virtual
// clock gives the same outputs as a paced run; an IMU dropout keeps the attitude coming,
// shows in health and the filter resumes; a commanded re-alignment levels again keeping
// the learnt errors; the alignment ends on command only while still; an encoder
// calibration run on the simulator fits a +-0.3 deg harmonic error, is refused while the
// vehicle moves and aborts when it starts moving; stopped tables hold their angles;
// simulated GNSS fixes are fused only while gnss_aided is requested, the mode falls back
// without a jump when they stop, and bad fixes are counted and skipped.
#include <algorithm>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "daemon/config.h"
#include "daemon/embedded_config.h"
#include "daemon/fusion_core.h"
#include "daemon/replay_backend.h"
#include "daemon/sim_backend.h"
#include "fusion/units.h"
#include "sensors/csv/samples_csv.h"

using namespace twinspin;
using namespace twinspin::daemon;

namespace {

struct Recorder final : Outputs {
  std::vector<twinspin_bus_Attitude> attitudes;
  std::vector<twinspin_bus_ErrorEstimates> errors;
  std::vector<std::string> notes;
  std::size_t samples = 0;
  void attitude(const twinspin_bus_Attitude& a) override { attitudes.push_back(a); }
  void estimates(const twinspin_bus_ErrorEstimates& e) override { errors.push_back(e); }
  void sample(const twinspin_bus_SyncedSample& /*s*/) override { ++samples; }
  void note(bool /*warning*/, const std::string& text) override { notes.push_back(text); }
};

/// The motor thread's law changes, straight to the simulated tables (no thread).
struct SimTables final : TableLaws {
  SimMotor& motor;
  motor::ModulationLaw a, b;
  int constant = 0, modulated = 0;
  SimTables(SimMotor& m, const DaemonConfig& c) : motor(m), a(c.tables.a), b(c.tables.b) {}
  void constant_rate(double rate) override {
    motor::ModulationLaw law;
    law.kind = motor::ModulationLaw::Kind::kConstantRate;
    law.rate = rate;
    motor.laws_changed(law, law);
    ++constant;
  }
  void modulate() override {
    motor.laws_changed(a, b);
    ++modulated;
  }
};

DaemonConfig sim_config(double duration_s, double time_scale) {
  DaemonConfig c = parse_daemon_config(kEmbeddedConfig, "embedded");
  c.sim.options.duration = duration_s;
  c.sim.options.profile.still_duration = 20.0;
  c.sim.time_scale = time_scale;
  return c;
}

/// Runs the whole simulation through a core; `each` sees the core after every sample.
template <class F>
SimTables run_sim(const DaemonConfig& c, Recorder& rec, F&& each) {
  auto rig = std::make_shared<SimRig>(c.sim);
  SimSensors sensors(rig);
  SimMotor motor(rig);
  SimTables tables(motor, c);
  FusionCore core(c.estimator, c.publish, mode_options(c), calibration_options(c), rec, &tables);
  SyncedSample s;
  std::int64_t stamp = 0;
  GnssFix fix;
  while (sensors.read(s, stamp)) {
    core.on_sample(s, stamp);
    if (sensors.gnss(fix)) core.gnss(fix);  // as the fusion thread does
    each(core, s);
  }
  return tables;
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
      result = core.command({"mode.alignment", true, 30.0 * kDeg});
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
  FusionCore core(c.estimator, c.publish, mode_options(c), calibration_options(c), from_file, nullptr);
  SyncedSample s;
  std::int64_t stamp = 0;
  while (replay.read(s, stamp)) core.on_sample(s, stamp);
  std::remove(file.c_str());
  ASSERT_EQ(from_file.attitudes.size(), from_sim.attitudes.size());
  for (std::size_t i = 0; i < from_sim.attitudes.size(); ++i)
    for (int k = 0; k < 4; ++k) ASSERT_EQ(from_file.attitudes[i].q_b_n[k], from_sim.attitudes[i].q_b_n[k]) << i;
}

TEST(DaemonModes, RealignmentKeepsTheLearntBiasesAndLevelsAgainWithTheNewHeading) {
  // GIVEN the vehicle still, the filter running since 10 s
  DaemonConfig c = sim_config(60.0, 0.0);
  c.sim.options.profile.kind = sim::ProfileKind::kStill;
  const ErrorPrior table1 = TwinEstimator(c.estimator).learned();
  Recorder rec;
  CommandResult result;
  double before = 0.0, after = 0.0;
  run_sim(c, rec, [&](FusionCore& core, const SyncedSample& s) {
    const auto k = std::lround(s.t * 100.0);
    if (k == 4000) {
      before = core.snapshot().prior.P.diagonal().segment<3>(state::kEpsA).cwiseSqrt().maxCoeff();
      // WHEN a re-alignment with a new heading is commanded
      result = core.command({"mode.alignment", true, 10.0 * kDeg});
    }
    if (k == 4001) after = core.snapshot().prior.P.diagonal().segment<3>(state::kEpsA).cwiseSqrt().maxCoeff();
  });
  ASSERT_TRUE(result.accepted) << result.reason;
  // THEN the gyro bias sigmas go on from where they were (the estimator was not rebuilt) ...
  const double initial = table1.P.diagonal().segment<3>(state::kEpsA).cwiseSqrt().maxCoeff();
  EXPECT_LT(before, 0.5 * initial) << before / kDph << " vs Table 1 " << initial / kDph << " deg/h";
  EXPECT_NEAR(after, before, 0.02 * before);
  // ... the attitude levels again with the new heading, then autonomous
  EXPECT_EQ(rec.attitudes[3990].mode, twinspin_bus_MODE_AUTONOMOUS);
  EXPECT_EQ(rec.attitudes[4100].mode, twinspin_bus_MODE_ALIGNMENT);
  EXPECT_NEAR(rec.attitudes[4100].euler_rad[0], 10.0 * kDeg, 1e-9);
  EXPECT_EQ(rec.attitudes.back().mode, twinspin_bus_MODE_AUTONOMOUS);
}

TEST(DaemonModes, AlignmentFinishesOnCommandWhileStillAndIsRefusedWhileMoving) {
  // GIVEN alignment.finish: command, the paper scenario still until 30 s
  DaemonConfig c = sim_config(45.0, 0.0);
  c.sim.options.profile.still_duration = 30.0;
  c.estimator.alignment.finish_automatically = false;
  Recorder rec;
  CommandResult at15, at16, at40;
  std::uint8_t waiting_at14 = 255;
  run_sim(c, rec, [&](FusionCore& core, const SyncedSample& s) {
    const auto k = std::lround(s.t * 100.0);
    if (k == 1400) {
      twinspin_bus_Health h{};
      core.fill_health(h);
      waiting_at14 = h.alignment.waiting_for;
    }
    if (k == 1500) at15 = core.command({"mode.autonomous"});
    if (k == 1600) at16 = core.command({"mode.alignment"});
    if (k == 4000) at40 = core.command({"mode.autonomous"});
  });
  // THEN the alignment waits for the command (Health says so), ends on it while still ...
  EXPECT_EQ(waiting_at14, twinspin_bus_ALIGN_READY);
  ASSERT_TRUE(at15.accepted) << at15.reason;
  EXPECT_EQ(rec.attitudes[1550].mode, twinspin_bus_MODE_AUTONOMOUS);
  ASSERT_TRUE(at16.accepted) << at16.reason;
  EXPECT_EQ(rec.attitudes[1650].mode, twinspin_bus_MODE_ALIGNMENT);
  // ... and is refused with the estimator's reason once the vehicle moves
  EXPECT_FALSE(at40.accepted);
  EXPECT_NE(at40.reason.find("alignment cannot finish: vehicle moving"), std::string::npos) << at40.reason;
  EXPECT_EQ(rec.attitudes.back().mode, twinspin_bus_MODE_ALIGNMENT);
}

namespace {

/// max over a turn of |a(phi) - b(phi)|, rad.
double table_difference(const std::vector<EncoderHarmonic>& truth, const EncoderCorrection& fit) {
  double m = 0.0;
  for (int i = 0; i < 3600; ++i) {
    const double phi = 2.0 * std::numbers::pi * i / 3600.0;
    m = std::max(m, std::abs(encoder_systematic_error(truth, phi) - fit.error(phi)));
  }
  return m;
}

}  // namespace

TEST(DaemonCalibration, EncoderRunOnTheSimulatorFitsAHarmonicErrorOfPointThreeDegrees) {
  // GIVEN both encoders with a systematic error of up to ~0.3 deg, the vehicle still
  DaemonConfig c = sim_config(200.0, 0.0);
  c.sim.options.profile.kind = sim::ProfileKind::kStill;
  c.sim.options.encoder_harmonics_a = {{1, 0.2 * kDeg, -0.15 * kDeg}, {2, 0.06 * kDeg, 0.04 * kDeg}};
  c.sim.options.encoder_harmonics_b = {{1, -0.1 * kDeg, 0.22 * kDeg}, {3, 0.05 * kDeg, -0.03 * kDeg}};
  const auto& truth_a = c.sim.options.encoder_harmonics_a;
  const auto& truth_b = c.sim.options.encoder_harmonics_b;
  ASSERT_GT(table_difference(truth_a, EncoderCorrection{}), 0.25 * kDeg);
  ASSERT_GT(table_difference(truth_b, EncoderCorrection{}), 0.25 * kDeg);
  Recorder rec;
  CommandResult r;
  std::vector<std::uint8_t> states;  // Health's calibration state, as it changed
  double progress_mid = -1.0, residual_a = 0.0, residual_b = 0.0, enc_min = 1e9, enc_max = -1e9, unwrapped = 0.0,
         prev_enc = 0.0;
  EncoderCorrection fit_a, fit_b;
  const SimTables tables = run_sim(c, rec, [&](FusionCore& core, const SyncedSample& s) {
    const auto k = std::lround(s.t * 100.0);
    // WHEN the run is commanded after the alignment: 120 s at 36 deg/s (12 revolutions)
    if (k == 2000) r = core.command({"calibrate.encoders", false, 0.0, 120.0, 36.0 * kDeg});
    twinspin_bus_Health h{};
    core.fill_health(h);
    if (states.empty() || states.back() != h.calibration.state) states.push_back(h.calibration.state);
    if (k == 8000) progress_mid = h.calibration.progress;
    residual_a = h.calibration.residual_rms_a;
    residual_b = h.calibration.residual_rms_b;
    fit_a = core.estimator().options().encoder_a;
    fit_b = core.estimator().options().encoder_b;
    // The last 20 s: the table's span (modulation: +-90 deg; constant rate: 720 deg).
    if (k >= 18000) {
      if (k > 18000) unwrapped += wrap_pi(s.enc_a - prev_enc);
      enc_min = std::min(enc_min, unwrapped);
      enc_max = std::max(enc_max, unwrapped);
    }
    prev_enc = s.enc_a;
  });
  ASSERT_TRUE(r.accepted) << r.reason;
  // THEN Health said running, then done
  ASSERT_EQ(states.size(), 3u);
  EXPECT_EQ(states[0], twinspin_bus_CALIBRATION_IDLE);
  EXPECT_EQ(states[1], twinspin_bus_CALIBRATION_RUNNING);
  EXPECT_EQ(states[2], twinspin_bus_CALIBRATION_DONE);
  EXPECT_GT(progress_mid, 0.3);
  EXPECT_LT(progress_mid, 0.6);
  // AND the tables in use leave less than the encoder noise (0.036 deg) of the error
  const double left_a = table_difference(truth_a, fit_a), left_b = table_difference(truth_b, fit_b);
  std::printf("calibration: error left A %.4f deg, B %.4f deg; fit residual RMS A %.4f deg, B %.4f deg\n",
              left_a / kDeg, left_b / kDeg, residual_a / kDeg, residual_b / kDeg);
  EXPECT_LT(left_a, 0.036 * kDeg);
  EXPECT_LT(left_b, 0.036 * kDeg);
  EXPECT_LT(residual_a, 0.05 * kDeg);  // encoder noise 0.036 deg and quantisation
  // AND the tables went to the constant rate once and back to the modulation once
  EXPECT_EQ(tables.constant, 1);
  EXPECT_EQ(tables.modulated, 1);
  EXPECT_LT(enc_max - enc_min, 200.0 * kDeg);
  EXPECT_GT(enc_max - enc_min, 90.0 * kDeg);
  ASSERT_FALSE(rec.notes.empty());
  EXPECT_NE(rec.notes.back().find("encoder calibration done"), std::string::npos) << rec.notes.back();
}

TEST(DaemonCalibration, RefusedWhileTheVehicleMovesAndAbortedWhenItStartsMoving) {
  // GIVEN the paper scenario: still until 40 s, then moving
  DaemonConfig c = sim_config(55.0, 0.0);
  c.sim.options.profile.still_duration = 40.0;
  Recorder rec;
  CommandResult at20, at50;
  std::uint8_t state_end = 255, failure_end = 255;
  double failed_at = -1.0;
  const SimTables tables = run_sim(c, rec, [&](FusionCore& core, const SyncedSample& s) {
    const auto k = std::lround(s.t * 100.0);
    if (k == 2000) at20 = core.command({"calibrate.encoders"});
    if (failed_at < 0 && core.calibration().state == CalibrationState::kFailed) failed_at = s.t;
    if (k == 5000) at50 = core.command({"calibrate.encoders"});
    twinspin_bus_Health h{};
    core.fill_health(h);
    state_end = h.calibration.state;
    failure_end = h.calibration.failure;
  });
  // THEN the run started while still was aborted when the motion began, saying why ...
  ASSERT_TRUE(at20.accepted) << at20.reason;
  EXPECT_EQ(state_end, twinspin_bus_CALIBRATION_FAILED);
  EXPECT_EQ(failure_end, twinspin_bus_CALIBRATION_VEHICLE_MOVED);
  EXPECT_GT(failed_at, 40.0);
  EXPECT_LT(failed_at, 43.0);
  EXPECT_EQ(tables.modulated, 1);  // the modulation resumed
  ASSERT_FALSE(rec.notes.empty());
  EXPECT_NE(rec.notes.back().find("failed at t 4"), std::string::npos) << rec.notes.back();
  EXPECT_NE(rec.notes.back().find("the vehicle moved"), std::string::npos) << rec.notes.back();
  // ... and a new one is refused while moving
  EXPECT_FALSE(at50.accepted);
  EXPECT_NE(at50.reason.find("moving"), std::string::npos) << at50.reason;
}

TEST(DaemonCalibration, CancelEndsTheRunKeepsTheOldTablesAndResumesTheModulation) {
  // GIVEN a still vehicle, a calibration run started at 20 s
  DaemonConfig c = sim_config(40.0, 0.0);
  c.sim.options.profile.kind = sim::ProfileKind::kStill;
  c.sim.options.encoder_harmonics_a = {{1, 0.2 * kDeg, 0.0}};
  Recorder rec;
  CommandResult before, start, cancel, again;
  std::uint8_t state_end = 255, failure_end = 255;
  std::size_t tables_end = 99;
  const SimTables tables = run_sim(c, rec, [&](FusionCore& core, const SyncedSample& s) {
    const auto k = std::lround(s.t * 100.0);
    if (k == 1500) before = core.command({"calibrate.cancel"});
    if (k == 2000) start = core.command({"calibrate.encoders", false, 0.0, 120.0, 36.0 * kDeg});
    // WHEN it is cancelled at 30 s, and once more after that
    if (k == 3000) cancel = core.command({"calibrate.cancel"});
    if (k == 3001) again = core.command({"calibrate.cancel"});
    twinspin_bus_Health h{};
    core.fill_health(h);
    state_end = h.calibration.state;
    failure_end = h.calibration.failure;
    tables_end = core.estimator().options().encoder_a.size();
  });
  // THEN a cancel without a run is refused, the run's cancel accepted, Health says
  // failed / cancelled, the old (empty) tables stay and the modulation resumed
  EXPECT_FALSE(before.accepted);
  EXPECT_NE(before.reason.find("no encoder calibration is running"), std::string::npos) << before.reason;
  ASSERT_TRUE(start.accepted) << start.reason;
  EXPECT_TRUE(cancel.accepted) << cancel.reason;
  EXPECT_FALSE(again.accepted);
  EXPECT_EQ(state_end, twinspin_bus_CALIBRATION_FAILED);
  EXPECT_EQ(failure_end, twinspin_bus_CALIBRATION_CANCELLED);
  EXPECT_EQ(tables_end, 0u);
  EXPECT_EQ(tables.constant, 1);
  EXPECT_EQ(tables.modulated, 1);
  ASSERT_FALSE(rec.notes.empty());
  EXPECT_NE(rec.notes.back().find("cancelled"), std::string::npos) << rec.notes.back();
}

namespace {

/// The still scenario with the simulated receiver at 5 Hz (config/sim.yaml) and an outage.
DaemonConfig gnss_config(double duration_s) {
  DaemonConfig c = sim_config(duration_s, 0.0);
  c.sim.options.profile.kind = sim::ProfileKind::kStill;
  c.sim.gnss.rate_hz = 5.0;
  c.sim.gnss.sigma_v = 0.1;
  c.sim.gnss.outages = {{40.0, 50.0}};
  return c;
}

/// Rotation between two published attitudes, rad.
double rotation(const twinspin_bus_Attitude& a, const twinspin_bus_Attitude& b) {
  const Quat qa(a.q_b_n[0], a.q_b_n[1], a.q_b_n[2], a.q_b_n[3]), qb(b.q_b_n[0], b.q_b_n[1], b.q_b_n[2], b.q_b_n[3]);
  return (qa.conjugate() * qb).vec().norm() * 2.0;
}

}  // namespace

TEST(DaemonGnss, FixesAreFusedWhileRequestedAndTheModeFallsBackWithoutAJumpWhenTheyStop) {
  // GIVEN fixes from the simulator's receiver, none from 40 s to 50 s
  const DaemonConfig c = gnss_config(60.0);
  Recorder rec;
  CommandResult at25, at52, at58;
  std::uint64_t given_at24 = 1, unused_at24 = 0, used_at32 = 0, used_at38 = 0, given_at58 = 0, given_end = 0;
  bool requested_at45 = true;
  run_sim(c, rec, [&](FusionCore& core, const SyncedSample& s) {
    const auto k = std::lround(s.t * 100.0);
    if (k == 2400) {
      given_at24 = core.stats().gnss_fixes;
      unused_at24 = core.gnss_counters().unused;
    }
    // WHEN gnss_aided is requested after the alignment
    if (k == 2500) at25 = core.command({"mode.gnss_aided"});
    if (k == 3200) used_at32 = core.stats().gnss_used;
    if (k == 3800) used_at38 = core.stats().gnss_used;
    if (k == 4500) requested_at45 = core.gnss_requested();
    if (k == 5200) at52 = core.command({"mode.gnss_aided"});
    if (k == 5800) {
      at58 = core.command({"mode.autonomous"});
      given_at58 = core.stats().gnss_fixes;
    }
    given_end = core.stats().gnss_fixes;
  });
  // THEN before the request the fixes are counted but not given to the estimator
  EXPECT_EQ(given_at24, 0u);
  EXPECT_GT(unused_at24, 50u);
  ASSERT_TRUE(at25.accepted) << at25.reason;
  EXPECT_NE(at25.reason.find("the fixes go to the estimator"), std::string::npos) << at25.reason;
  // ... after it the estimate is aided and the fixes are used (the counter grows)
  EXPECT_EQ(rec.attitudes[3000].mode, twinspin_bus_MODE_GNSS_AIDED);
  EXPECT_GT(used_at38, used_at32 + 20);
  // ... the outage ends the aiding by itself, and the request with it (Health agrees)
  EXPECT_EQ(rec.attitudes[4500].mode, twinspin_bus_MODE_AUTONOMOUS);
  EXPECT_FALSE(requested_at45);
  std::size_t switch_at = 0;
  for (std::size_t i = 3900; i < 4500 && switch_at == 0; ++i)
    if (rec.attitudes[i].mode != rec.attitudes[i - 1].mode) switch_at = i;
  ASSERT_GT(switch_at, 0u);
  double largest = 0.0;
  for (std::size_t i = switch_at - 50; i < switch_at + 50; ++i)
    largest = std::max(largest, rotation(rec.attitudes[i - 1], rec.attitudes[i]));
  EXPECT_LT(largest, 0.05 * kDeg) << "attitude change per sample across the switch at sample " << switch_at;
  // ... fixes again: aided again; mode.autonomous stops using them at once
  ASSERT_TRUE(at52.accepted) << at52.reason;
  EXPECT_EQ(rec.attitudes[5700].mode, twinspin_bus_MODE_GNSS_AIDED);
  ASSERT_TRUE(at58.accepted) << at58.reason;
  EXPECT_EQ(rec.attitudes[5801].mode, twinspin_bus_MODE_AUTONOMOUS);
  EXPECT_EQ(rec.attitudes.back().mode, twinspin_bus_MODE_AUTONOMOUS);
  EXPECT_EQ(given_end, given_at58);
}

TEST(DaemonGnss, WithoutTheRequestFixesAreNotUsed) {
  Recorder rec;
  std::uint64_t given = 1, unused = 0;
  run_sim(gnss_config(30.0), rec, [&](FusionCore& core, const SyncedSample&) {
    given = core.stats().gnss_fixes;
    unused = core.gnss_counters().unused;
  });
  EXPECT_EQ(given, 0u);
  EXPECT_GT(unused, 100u);  // 5 Hz over 30 s, all counted
  for (const auto& a : rec.attitudes) ASSERT_NE(a.mode, twinspin_bus_MODE_GNSS_AIDED);
}

TEST(DaemonGnss, ABadFixIsCountedAndSkipped) {
  // GIVEN a core aided by the simulator's fixes
  DaemonConfig c = gnss_config(30.0);
  c.sim.gnss.outages.clear();
  Recorder rec;
  bool nan_sigma = true, absurd_sigma = true, zero_sigma = true, nan_velocity = true, far_time = true;
  std::uint64_t invalid = 0, given_before = 0, given_after = 1;
  bool bus_virtual = true;
  twinspin_bus_Health h{};
  run_sim(c, rec, [&](FusionCore& core, const SyncedSample& s) {
    const auto k = std::lround(s.t * 100.0);
    if (k == 2200) {
      ASSERT_TRUE(core.command({"mode.gnss_aided"}).accepted);
    }
    if (k == 2801) {
      // WHEN fixes with a NaN or absurd sigma, a NaN velocity or a time far off arrive
      GnssFix f;
      f.t = s.t;
      f.lat = c.estimator.latitude;
      f.sigma_v = 0.1;
      given_before = core.stats().gnss_fixes;
      GnssFix bad = f;
      bad.sigma_v = std::numeric_limits<double>::quiet_NaN();
      nan_sigma = core.gnss(bad);
      bad.sigma_v = 1e6;
      absurd_sigma = core.gnss(bad);
      bad.sigma_v = 0.0;
      zero_sigma = core.gnss(bad);
      bad = f;
      bad.v_n.x() = std::numeric_limits<double>::quiet_NaN();
      nan_velocity = core.gnss(bad);
      bad = f;
      bad.t = s.t + 1000.0;
      far_time = core.gnss(bad);
      given_after = core.stats().gnss_fixes;
      invalid = core.gnss_counters().invalid;
      // A bus fix on a virtual clock: its stamp cannot be placed on the sample time.
      twinspin_bus_GnssFix b{};
      b.sigma_velocity_mps = 0.1;
      b.latitude_rad = c.estimator.latitude;
      core.set_time_scale(0.0);
      bus_virtual = core.gnss_fix(b, b.stamp_ns);
      core.set_time_scale(1.0);
    }
    if (k == 2900) core.fill_health(h);
  });
  // THEN each is refused and counted, none reaches the estimator, and the aiding goes on
  EXPECT_FALSE(nan_sigma);
  EXPECT_FALSE(absurd_sigma);
  EXPECT_FALSE(zero_sigma);
  EXPECT_FALSE(nan_velocity);
  EXPECT_FALSE(far_time);
  EXPECT_FALSE(bus_virtual);
  EXPECT_EQ(invalid, 5u);
  EXPECT_EQ(given_after, given_before);
  EXPECT_EQ(h.gnss.invalid, 6u);
  EXPECT_TRUE(h.gnss.requested);
  EXPECT_TRUE(h.gnss.aided);
  EXPECT_GT(h.gnss.used, 20u);
  EXPECT_EQ(rec.attitudes.back().mode, twinspin_bus_MODE_GNSS_AIDED);
}

TEST(DaemonGnss, BusFixStampedAtTheEndsOfTheClockIsRefused) {
  // GIVEN a core with samples, on a real-time clock
  Recorder rec;
  bool earliest = true, latest = true;
  GnssCounters before, after;
  run_sim(gnss_config(3.0), rec, [&](FusionCore& core, const SyncedSample& s) {
    if (std::lround(s.t * 100.0) != 200) return;
    core.set_time_scale(1.0);
    // WHEN bus fixes stamped at the smallest and largest CLOCK_MONOTONIC ns arrive
    twinspin_bus_GnssFix b{};
    b.sigma_velocity_mps = 0.1;
    const std::int64_t now = 1'000'000'000'000;
    before = core.gnss_counters();
    b.stamp_ns = std::numeric_limits<std::int64_t>::min();
    earliest = core.gnss_fix(b, now);
    b.stamp_ns = std::numeric_limits<std::int64_t>::max();
    latest = core.gnss_fix(b, now);
    after = core.gnss_counters();
  });
  // THEN both are refused and counted (the stamp difference does not overflow)
  EXPECT_FALSE(earliest);
  EXPECT_FALSE(latest);
  EXPECT_EQ(after.stale, before.stale + 1);
  EXPECT_EQ(after.future, before.future + 1);
}

TEST(DaemonGnss, BusFixesStampedInTheFutureTooOldOrTooFastAreRefusedCountedAndDoNotHoldBackTheNext) {
  // GIVEN a still vehicle whose receiver's fixes come as bus fixes, received at their stamp
  DaemonConfig c = gnss_config(30.0);
  c.sim.gnss.outages.clear();
  auto rig = std::make_shared<SimRig>(c.sim);
  SimSensors sensors(rig);
  Recorder rec;
  FusionCore core(c.estimator, c.publish, mode_options(c), calibration_options(c), rec, nullptr);
  core.set_gnss_limits(c.gnss_input);
  SyncedSample s;
  std::int64_t stamp = 0;
  GnssFix fix;
  std::uint64_t used_at_25 = 0, given_before = 0, given_after = 1;
  bool future = true, stale = true, fast = true;
  twinspin_bus_Health h{};
  while (sensors.read(s, stamp)) {
    core.on_sample(s, stamp);
    const auto k = std::lround(s.t * 100.0);
    if (sensors.gnss(fix)) {
      twinspin_bus_GnssFix b{};
      b.stamp_ns = stamp;
      b.latitude_rad = fix.lat;
      b.longitude_rad = fix.lon;
      b.height_m = fix.h;
      for (int i = 0; i < 3; ++i) b.velocity_enu[i] = fix.v_n[i];
      b.sigma_position_m = fix.sigma_p;
      b.sigma_velocity_mps = fix.sigma_v;
      if (k == 2500) {
        // WHEN one fix stamped 5 s ahead (it would wait in the estimator's time-ordered queue
        // and hold back every real fix for 5 s), one 5 s old and one at 500 m/s arrive first
        given_before = core.stats().gnss_fixes;
        twinspin_bus_GnssFix bad = b;
        bad.stamp_ns = stamp + 5LL * 1'000'000'000;
        future = core.gnss_fix(bad, stamp);
        bad.stamp_ns = stamp - 5LL * 1'000'000'000;
        stale = core.gnss_fix(bad, stamp);
        bad = b;
        bad.velocity_enu[0] = 500.0;
        fast = core.gnss_fix(bad, stamp);
        given_after = core.stats().gnss_fixes;
        used_at_25 = core.stats().gnss_used;
      }
      EXPECT_TRUE(core.gnss_fix(b, stamp)) << s.t;
    }
    if (k == 2200) {
      EXPECT_TRUE(core.command({"mode.gnss_aided"}).accepted);
    }
  }
  core.fill_health(h);
  // THEN each is refused and counted by its reason, none reaches the estimator
  EXPECT_FALSE(future);
  EXPECT_FALSE(stale);
  EXPECT_FALSE(fast);
  EXPECT_EQ(given_after, given_before);
  EXPECT_EQ(h.gnss.refused_future, 1u);
  EXPECT_EQ(h.gnss.refused_stale, 1u);
  EXPECT_EQ(h.gnss.refused_speed, 1u);
  EXPECT_EQ(h.gnss.invalid, 0u);
  // AND the real fixes after them are used (5 Hz for 5 s) and the aiding goes on
  EXPECT_GE(h.gnss.used - used_at_25, 20u);
  EXPECT_TRUE(h.gnss.aided);
  EXPECT_EQ(rec.attitudes.back().mode, twinspin_bus_MODE_GNSS_AIDED);
}
