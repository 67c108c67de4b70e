// The daemon's persisted learned state (daemon/learned_state.h) and its encoder
// calibration command, end to end:
//   * in process: a valid file becomes the estimator's prior (aged by its age, its
//     encoder tables used); corrupt, other-format, foreign-rig and too-old files are
//     ignored with the reason; the rig id follows the simulator's rig;
//   * as processes (twinspind, twinspinctl; UDP, RouDi not used; under the ctest lock
//     "roudi" with the other daemon process tests, so their CPU does not starve those):
//     run, stop, restart -> the prior is loaded and the gyro bias sigmas start small; a
//     corrupt, foreign or old file gives a warning, a Table 1 start and a daemon that
//     runs on and saves a good file; `twinspinctl calibrate encoders` is refused during
//     the alignment and runs to its end with --wait.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "daemon/config.h"
#include "daemon/embedded_config.h"
#include "daemon/learned_state.h"
#include "daemon/state_file.h"
#include "fusion/units.h"
#include "tests/support/daemon_runner.h"
#include "twinspin.h"

using namespace twinspin;
using namespace twinspin::daemon;
using twinspin::testing::eventually;
using twinspin::testing::lines_of;
using twinspin::testing::slurp;
using twinspin::testing::tool_path;

namespace {

DaemonConfig embedded() { return parse_daemon_config(kEmbeddedConfig, "embedded"); }

/// A snapshot as a run would leave it: small bias sigmas, an encoder table.
LearnedSnapshot learnt(const DaemonConfig& c) {
  LearnedSnapshot s;
  s.prior = TwinEstimator(c.estimator).learned();
  for (int i = 0; i < 3; ++i) {
    s.prior.P(state::kEpsA + i, state::kEpsA + i) = std::pow(5.0 * kDph, 2);
    s.prior.P(state::kEpsB + i, state::kEpsB + i) = std::pow(5.0 * kDph, 2);
  }
  s.prior.x(state::kEpsA + 2) = 100.0 * kDph;
  s.encoder_a = EncoderCorrection({{1, 0.1 * kDeg, -0.05 * kDeg}});
  return s;
}

/// The [value, sigma] of a state in an estimates JSON line; sigma NaN when missing.
double json_state_sigma(const std::string& json, const std::string& name) {
  const std::string k = "\"" + name + "\": [";
  const std::size_t p = json.find(k);
  if (p == std::string::npos) return std::nan("");
  const std::size_t comma = json.find(',', p + k.size());
  return std::strtod(json.c_str() + comma + 1, nullptr);
}

}  // namespace

TEST(LearnedState, AValidFileBecomesTheAgedPriorAndBadOnesAreIgnoredWithTheReason) {
  const DaemonConfig c = embedded();
  const std::string dir = ::testing::TempDir() + "learned_state_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/learned.yaml";
  const double now = 1.9e9;
  const LearnedSnapshot snap = learnt(c);
  save_state(file, to_learned_state(snap, rig_id(c), now - 3600.0));

  // GIVEN a valid file an hour old: the prior, aged by theta^2 x 1 h on the biases
  PriorStatus st;
  EstimatorOptions o = startup_options(c, file, now, st);
  EXPECT_EQ(st.code, twinspin_bus_PRIOR_LOADED) << st.text;
  ASSERT_TRUE(o.prior.has_value());
  EXPECT_NEAR(st.age_s, 3600.0, 1e-6);
  const double theta = std::max(snap.prior.theta, c.estimator.filter.theta);
  EXPECT_NEAR(o.prior->P(state::kEpsA, state::kEpsA), std::pow(5.0 * kDph, 2) + theta * theta * 3600.0, 1e-18);
  EXPECT_DOUBLE_EQ(o.prior->x(state::kEpsA + 2), 100.0 * kDph);
  EXPECT_EQ(o.encoder_a.size(), 1u);  // the file's encoder table replaces the config's (none)
  EXPECT_NE(st.text.find("loaded from"), std::string::npos) << st.text;

  // AND every bad file: no prior, the config's encoder tables, the reason
  const std::string text = slurp(file);
  struct Case {
    std::string name, content;
    std::uint8_t code;
    const char* words;
  };
  std::string flipped = text;
  flipped[text.find("theta: ") + 9] ^= 0x01;
  std::string other = text.substr(0, text.rfind("checksum: "));
  other.replace(other.find("format: 1"), 9, "format: 2");
  other += fmt::format("checksum: {:016x}\n", fnv1a64(other));
  DaemonConfig foreign = c;
  foreign.sim.options.seed = 2;  // another simulated rig
  const std::vector<Case> cases = {
      {"truncated", text.substr(0, text.size() / 2), twinspin_bus_PRIOR_CORRUPT, "no checksum line"},
      {"flipped", flipped, twinspin_bus_PRIOR_CORRUPT, "checksum mismatch"},
      {"other format", other, twinspin_bus_PRIOR_OTHER_FORMAT, "format is not 1"},
  };
  for (const Case& k : cases) {
    std::ofstream(file, std::ios::trunc) << k.content;
    o = startup_options(c, file, now, st);
    EXPECT_EQ(st.code, k.code) << k.name << ": " << st.text;
    EXPECT_FALSE(o.prior.has_value()) << k.name;
    EXPECT_EQ(o.encoder_a.size(), 0u) << k.name;
    EXPECT_NE(st.text.find(k.words), std::string::npos) << k.name << ": " << st.text;
  }
  std::ofstream(file, std::ios::trunc) << text;
  o = startup_options(foreign, file, now, st);
  EXPECT_EQ(st.code, twinspin_bus_PRIOR_FOREIGN_RIG) << st.text;
  EXPECT_FALSE(o.prior.has_value());
  EXPECT_NE(rig_id(foreign), rig_id(c));
  o = startup_options(c, file, now + c.state.max_age_s, st);
  EXPECT_EQ(st.code, twinspin_bus_PRIOR_TOO_OLD) << st.text;
  EXPECT_FALSE(o.prior.has_value());
  o = startup_options(c, dir + "/none.yaml", now, st);
  EXPECT_EQ(st.code, twinspin_bus_PRIOR_NO_FILE) << st.text;
  std::filesystem::remove_all(dir);
}

TEST(LearnedState, TheStateFileDefaultsToSystemdsStateDirectory) {
  StateConfig s;
  std::string why;
  EXPECT_EQ(state_path(s, "/var/lib/twinspin:/var/lib/other", why), "/var/lib/twinspin/learned.yaml");
  s.file = "/tmp/x.yaml";
  EXPECT_EQ(state_path(s, "/var/lib/twinspin", why), "/tmp/x.yaml");
  s.enabled = false;
  EXPECT_EQ(state_path(s, "/var/lib/twinspin", why), "");
  EXPECT_NE(why.find("enabled is false"), std::string::npos) << why;
}

class DaemonState : public twinspin::testing::DaemonTest {
 protected:
  /// The still scenario on UDP (no RouDi involved), `duration` s of simulated data.
  /// config/sim.yaml for these tests: still, UDP, no samples topic, Health at 5 Hz; plus
  /// `more` edits (pattern, replacement).
  std::string config(double duration_s, const std::string& time_scale,
                     std::vector<std::pair<std::string, std::string>> more = {}) {
    std::vector<std::pair<std::string, std::string>> edits = {
        {"sim.time_scale", time_scale}, {"sim.duration_s", fmt::format("{}", duration_s)},
        {"sim.scenario", "still"},      {"dds.shared_memory", "off"},
        {"publish.samples", "false"},   {"publish.health_hz", "5"}};
    edits.insert(edits.end(), more.begin(), more.end());
    return write_config(edits);
  }
  /// Runs the daemon until its simulated data ends; its exit code.
  int run_to_end(const std::string& cfg, double timeout_s) {
    start_daemon(cfg);
    return daemon_.wait(timeout_s);
  }
};

TEST_F(DaemonState, RunStopRestartLoadsThePriorAndTheBiasSigmasStartSmall) {
  // GIVEN a first run of 150 s of still data (virtual clock), no state file yet, with the
  // shipped bank of 16 (how fast the bias sigmas grow again after a restart depends on
  // the theta grid the prior's weights fall on: a coarse grid of 4 reaches 3x theta^).
  // The learnt sigma is 0.20 of Table 1's after 150 s, 0.19 after 300 s (Release).
  const twinspin::testing::YamlEdits bank16 = {{"estimator.bank.size", "16"}};
  const std::string first = config(150, "0", bank16);
  ASSERT_EQ(run_to_end(first, 180.0), 0) << daemon_log();
  EXPECT_NE(daemon_log().find("no state file"), std::string::npos) << daemon_log();
  EXPECT_NE(daemon_log().find("state: saved at shutdown to " + path("learned.yaml")), std::string::npos)
      << daemon_log();
  const daemon::DaemonConfig c = daemon::load_daemon_config(first);
  const LoadResult saved = load_state(path("learned.yaml"), rig_id(c), unix_now_s(), 3600.0);
  ASSERT_TRUE(saved.state.has_value()) << saved.reason;
  const double table1 = c.estimator.filter.sigma_bias0;  // the filters' start without a prior
  const double learnt_sigma = std::sqrt(saved.state->prior.P.diagonal().segment<3>(state::kEpsA).maxCoeff());
  EXPECT_LT(learnt_sigma, 0.3 * table1) << learnt_sigma / kDph << " deg/h vs Table 1 " << table1 / kDph;

  // WHEN the daemon starts again (12 s of data at 2x real time) with a subscriber on the
  // estimates, its sensors held until the subscriber is matched
  const std::string second = config(12, "2", {{"publish.start_after_readers", "1"}, {"estimator.bank.size", "16"}});
  twinspin::testing::Child echo = this->echo(second, "estimates", "echo");
  start_daemon(second);
  EXPECT_EQ(daemon_.wait(120.0), 0) << daemon_log();
  EXPECT_TRUE(eventually(30.0, [&] {
    const auto lines = lines_of(slurp(path("echo.out")));
    return !lines.empty() && twinspin::testing::json_value(lines.back(), "t") > 11.8;
  })) << slurp(path("echo.err"));
  echo.stop(10.0);
  // THEN the log says the prior was loaded ...
  EXPECT_NE(daemon_log().find("state: prior loaded from " + path("learned.yaml")), std::string::npos) << daemon_log();
  // ... and the gyro bias sigmas start near the learnt ones, far below Table 1's
  const auto lines = lines_of(slurp(path("echo.out")));
  ASSERT_FALSE(lines.empty());
  std::size_t early = 0;
  for (const auto& line : lines) {
    const double t = twinspin::testing::json_value(line, "t");
    // From 1 s on: the filters start (from the prior) once their smoothing window is full.
    if (t < 1.0 || t > 10.0) continue;
    ++early;
    for (const char* name : {"eps_a_x", "eps_a_y", "eps_a_z"})
      EXPECT_LT(json_state_sigma(line, name), 0.5 * table1) << name << " at t " << t << ": " << line.substr(0, 200);
  }
  EXPECT_GT(early, 0u);
}

TEST_F(DaemonState, CorruptForeignOrOldFilesGiveAWarningATableOneStartAndTheDaemonRunsOn) {
  const std::string cfg = config(20, "0");
  const daemon::DaemonConfig c = daemon::load_daemon_config(cfg);
  const std::string file = path("learned.yaml");
  const LearnedSnapshot snap = learnt(c);
  struct Case {
    const char* name;
    std::string rig;
    double age_s;
    bool flip;
    const char* words;
  };
  const Case cases[] = {
      {"corrupt", rig_id(c), 60.0, true, "checksum mismatch"},
      {"foreign", "rig-of-someone-else", 60.0, false, "saved for rig 'rig-of-someone-else'"},
      {"old", rig_id(c), c.state.max_age_s + 3600.0, false, "s old, more than the limit"},
  };
  for (const Case& k : cases) {
    std::string text = serialise(to_learned_state(snap, k.rig, unix_now_s() - k.age_s));
    if (k.flip) text[text.find("x: [") + 6] ^= 0x04;
    std::ofstream(file, std::ios::trunc) << text;
    // WHEN the daemon starts with it
    ASSERT_EQ(run_to_end(cfg, 120.0), 0) << k.name << "\n" << daemon_log();
    // THEN a warning with the reason, a Table 1 start, a normal run that saves a good file
    const std::string log = daemon_log();
    EXPECT_NE(log.find("warning state: prior ignored: "), std::string::npos) << k.name << "\n" << log;
    EXPECT_NE(log.find(k.words), std::string::npos) << k.name << "\n" << log;
    EXPECT_NE(log.find("the filters start from Table 1"), std::string::npos) << k.name;
    EXPECT_NE(log.find("state: saved at shutdown"), std::string::npos) << k.name << "\n" << log;
    const LoadResult now = load_state(file, rig_id(c), unix_now_s(), 3600.0);
    EXPECT_TRUE(now.state.has_value()) << k.name << ": " << now.reason;
  }
}

TEST_F(DaemonState, CalibrateEncodersIsRefusedWhileAligningAndRunsToItsEndWithWait) {
  // GIVEN the still scenario at 10x real time, the alignment ending only on command (so
  // the refusal below does not race the levelling's 10 s = 1 s of wall time)
  const std::string cfg = config(3000, "10", {{"estimator.alignment.finish", "command"}});
  start_daemon(cfg);
  ASSERT_TRUE(daemon_ready(60.0)) << daemon_log();
  std::string out, err;
  // WHEN a run is asked for during the alignment: refused with the reason
  EXPECT_EQ(ctl(cfg, "calibrate encoders", out, err), 1) << out << err;
  EXPECT_NE(err.find("refused: alignment in progress"), std::string::npos) << err;
  EXPECT_EQ(ctl(cfg, "calibrate encoders --rate-dps 0.5", out, err), 3) << out << err;
  EXPECT_EQ(ctl(cfg, "calibrate encoders --duration-s 10 --rate-dps 36", out, err), 1) << out << err;
  EXPECT_NE(err.find("1 revolutions; the fit needs at least 5"), std::string::npos) << err;
  // AND the alignment ended on command (accepted once the levelling time is in)
  ASSERT_TRUE(eventually(60.0, [&] { return ctl(cfg, "mode autonomous", out, err) == 0; })) << out << err;
  ASSERT_TRUE(eventually(60.0,
                         [&] {
                           ctl(cfg, "echo attitude --json --count 1", out, err);
                           return out.find("\"mode\": \"autonomous\"") != std::string::npos;
                         }))
      << out << err;
  // THEN after it: 60 s at 36 deg/s run to the end, with the progress shown (asked again
  // while the stillness test's window is still filling after the alignment)
  int rc = -1;
  EXPECT_TRUE(eventually(60.0, [&] {
    rc = ctl(cfg, "--timeout 30 calibrate encoders --duration-s 60 --rate-dps 36 --wait", out, err);
    return rc != 1 || err.find("stillness is not yet known") == std::string::npos;
  })) << err;
  EXPECT_EQ(rc, 0) << out << err << daemon_log();
  EXPECT_NE(out.find("accepted: encoder calibration started"), std::string::npos) << out;
  EXPECT_NE(out.find("encoders running"), std::string::npos) << out;
  EXPECT_NE(out.find("encoders done: fit residual RMS"), std::string::npos) << out;
  EXPECT_TRUE(daemon_logged("table law: constant rate 36 deg/s", 30.0)) << daemon_log();
  // (the motor thread writes this line when it applies the law, after the reply)
  EXPECT_TRUE(daemon_logged("table law: modulation", 30.0)) << daemon_log();
  EXPECT_EQ(ctl(cfg, "status", out, err), 0) << err;
  EXPECT_NE(out.find("calibrate  encoders done"), std::string::npos) << out;
  EXPECT_NE(out.find("state      prior no file"), std::string::npos) << out;
  EXPECT_EQ(daemon_.stop(10.0), 0) << daemon_log();
}
