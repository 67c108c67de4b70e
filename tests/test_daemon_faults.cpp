// The daemon's faults, in-process: a motor backend that fails (throws, as a vanished GPIO
// chip makes libgpiod throw, or reports a fault) leaves the motor thread beating with the
// tables stopped and Health saying so; an output that fails (a DDS write error) is
// counted and the sample still reaches the filter; a log file that cannot be opened at
// start is a clean exit 2, and on SIGHUP leaves the log where it was; a prior from the
// state file is checked (encoder tables in range, a clock that went back).
#include <atomic>
#include <cerrno>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>

#include <gtest/gtest.h>

#include "daemon/bus/dds.h"
#include "daemon/config.h"
#include "daemon/embedded_config.h"
#include "daemon/fusion_core.h"
#include "daemon/learned_state.h"
#include "daemon/logging.h"
#include "daemon/motor_thread.h"
#include "daemon/sim_backend.h"
#include "tests/support/dds_certs.h"
#include "tests/support/eventually.h"
#include "tests/support/tool_runner.h"
#include "tests/support/yaml_edit.h"

using namespace twinspin;
using namespace twinspin::daemon;

namespace {

using twinspin::testing::eventually;

/// A motor backend whose driver fails after `fail_after` drive() calls: by throwing what
/// libgpiod throws when the chip is gone, or by reporting a fault.
struct FailingMotor final : MotorBackend {
  enum class How { kThrow, kFault };
  How how;
  long fail_after;
  std::atomic<long> drives{0}, stops{0};
  std::atomic<bool> is_running{true};
  FailingMotor(How h, long n) : how(h), fail_after(n) {}
  void drive(double, double, double, double) override {
    if (++drives > fail_after && how == How::kThrow)
      throw std::system_error(ENODEV, std::generic_category(), "gpiochip0 line 17");
  }
  void set_running(bool running) override {
    if (!running) ++stops;
    is_running = running;
  }
  void laws_changed(const motor::ModulationLaw&, const motor::ModulationLaw&) override {}
  [[nodiscard]] bool running() const override { return is_running; }
  [[nodiscard]] std::uint64_t faults() const override { return 0; }
  [[nodiscard]] std::string fault() const override {
    return how == How::kFault && drives.load() > fail_after ? "step generator: line 17 failed: No such device" : "";
  }
  [[nodiscard]] std::string describe() const override { return "failing"; }
};

std::shared_ptr<spdlog::logger> test_logger() {
  static auto log = std::make_shared<spdlog::logger>("test");
  return log;
}

void expect_failed_and_beating(MotorThread& thread, FailingMotor& backend, const std::string& reason) {
  ASSERT_TRUE(eventually(20.0, [&] { return thread.failed(); })) << "the motor thread never saw the failure";
  EXPECT_NE(thread.failure().find(reason), std::string::npos) << thread.failure();
  EXPECT_EQ(backend.stops.load(), 1) << "told to stop once";
  EXPECT_FALSE(backend.running());
  const twinspin_bus_MotorHealth h = thread.health();
  EXPECT_EQ(h.state, twinspin_bus_DEVICE_LOST);
  EXPECT_EQ(h.failure, twinspin_bus_MOTOR_DRIVER_FAILED);
  // The thread lives on (the watchdog keeps seeing it) and leaves the driver alone.
  // Two beats after a point in time: the loop has run at least one whole pass since then.
  const auto passes = [&] {
    for (int i = 0; i < 2; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      const auto since_t0 = [&] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      };
      if (!eventually(20.0, [&] { return thread.heartbeat().age_s() < since_t0(); })) return false;
    }
    return true;
  };
  const long drives = backend.drives.load();
  ASSERT_TRUE(passes()) << "the motor thread stopped beating";
  EXPECT_EQ(backend.drives.load(), drives);
  thread.set_tables(true);  // a start request after the failure: no effect
  ASSERT_TRUE(passes()) << "the motor thread stopped beating";
  EXPECT_FALSE(backend.running());
}

DaemonConfig sim_config(double duration_s) {
  DaemonConfig c = parse_daemon_config(kEmbeddedConfig, "embedded");
  c.sim.options.duration = duration_s;
  c.sim.options.profile.still_duration = 20.0;
  c.sim.time_scale = 0.0;
  return c;
}

}  // namespace

TEST(DaemonFaults, AMotorDriverThatThrowsStopsTheTablesAndShowsInHealthWhileTheThreadBeats) {
  FailingMotor backend(FailingMotor::How::kThrow, 5);
  MotorThread thread(backend, {}, {}, 200.0, test_logger());
  thread.start();
  expect_failed_and_beating(thread, backend, "gpiochip0 line 17");
  thread.stop();
}

TEST(DaemonFaults, AMotorDriverThatReportsAFaultStopsTheTablesAndShowsInHealth) {
  FailingMotor backend(FailingMotor::How::kFault, 5);
  MotorThread thread(backend, {}, {}, 200.0, test_logger());
  EXPECT_EQ(thread.health().failure, twinspin_bus_MOTOR_NO_FAILURE);
  thread.start();
  expect_failed_and_beating(thread, backend, "No such device");
  thread.stop();
}

namespace {

/// Outputs whose sample writer fails every other time (DDS write errors).
struct FailingOutputs final : Outputs {
  std::uint64_t written = 0, calls = 0, attitudes = 0;
  std::vector<std::string> notes;
  void attitude(const twinspin_bus_Attitude&) override { ++attitudes; }
  void estimates(const twinspin_bus_ErrorEstimates&) override {}
  void sample(const twinspin_bus_SyncedSample&) override {
    if (calls++ % 2 == 0) throw bus::DdsError("dds_write on t/samples: Out of resources");
    ++written;
  }
  void note(bool, const std::string& text) override { notes.push_back(text); }
};

}  // namespace

TEST(DaemonFaults, ADdsWriteErrorIsCountedAndTheSampleStillReachesTheFilter) {
  const DaemonConfig c = sim_config(5.0);
  auto rig = std::make_shared<SimRig>(c.sim);
  SimSensors sensors(rig);
  FailingOutputs out;
  FusionCore core(c.estimator, c.publish, mode_options(c), calibration_options(c), out, nullptr);
  SyncedSample s;
  std::int64_t stamp = 0;
  std::uint64_t n = 0;
  while (sensors.read(s, stamp)) {
    const std::uint64_t taken = core.stats().samples;
    core.on_sample(s, stamp);
    ++n;
    ASSERT_EQ(core.stats().samples, taken + 1) << "sample " << n << " did not reach the filter";
  }
  ASSERT_EQ(n, 500u);
  EXPECT_EQ(core.output_errors(), 250u);
  EXPECT_EQ(out.written, 250u);
  EXPECT_EQ(out.attitudes, 500u) << "the other outputs went on";
  ASSERT_FALSE(out.notes.empty());
  EXPECT_NE(out.notes.front().find("Out of resources"), std::string::npos) << out.notes.front();
  EXPECT_LE(out.notes.size(), 1u) << "noted once per 1000 errors, not per sample";
}

class DaemonFaultsFiles : public twinspin::testing::ToolTest {};

TEST_F(DaemonFaultsFiles, ALogFileThatCannotBeOpenedOnSighupLeavesTheLogWhereItWas) {
  spdlog::drop("main");  // loggers are process-wide: none left from an earlier test in this process
  LoggingConfig good;
  good.file = path("daemon.log");
  Logging logging(good);
  auto log = logging.get("main");
  log->info("first line");
  LoggingConfig bad = good;
  bad.file = path("");  // the test's directory: not a file
  try {
    logging.reopen(bad);
    FAIL() << "a directory was opened as the log file";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("logging.file '" + bad.file + "'"), std::string::npos) << e.what();
  }
  log->info("second line");
  const std::string text = twinspin::testing::slurp(good.file);
  EXPECT_NE(text.find("first line"), std::string::npos) << text;
  EXPECT_NE(text.find("second line"), std::string::npos) << text;
}

TEST_F(DaemonFaultsFiles, ALogFileThatCannotBeOpenedAtStartIsACleanExit2NamingIt) {
  const std::string dir = path("logs");
  std::filesystem::create_directories(dir);
  const std::string text = twinspin::testing::edited_yaml(
      twinspin::testing::slurp(std::string(TWINSPIN_SOURCE_DIR) + "/config/sim.yaml"), {{"logging.file", dir}});
  std::ofstream(path("bad-log.yaml")) << text;
  ASSERT_TRUE(twinspin::testing::make_dds_certs(path("dds-certs")));  // the shipped dds.security, next to it
  const std::string cmd = std::string("env -u JOURNAL_STREAM ") + TWINSPIN_DAEMON_PATH + " --config " +
                          path("bad-log.yaml") + " >" + path("out") + " 2>" + path("err");
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const std::string err = twinspin::testing::slurp(path("err"));
  EXPECT_NE(err.find("twinspind: logging.file '" + dir + "': cannot open"), std::string::npos) << err;
}

namespace {

/// A state file written by the daemon's saver from `s`, for the config `c`.
void save(const DaemonConfig& c, const std::string& file, const LearnedSnapshot& s) {
  StateSaver saver(file, rig_id(c), test_logger());
  ASSERT_TRUE(saver.save_now(s));
}

}  // namespace

TEST_F(DaemonFaultsFiles, APriorSavedInTheFutureIsRefusedTheClockWentBack) {
  const DaemonConfig c = sim_config(10.0);
  LearnedSnapshot s;
  s.prior.P = StateMat::Identity() * 1e-6;
  save(c, path("learned.yaml"), s);
  PriorStatus st;
  (void)startup_options(c, path("learned.yaml"), unix_now_s() - 30.0, st);  // a small NTP step back: fine
  EXPECT_EQ(st.code, twinspin_bus_PRIOR_LOADED) << st.text;
  (void)startup_options(c, path("learned.yaml"), unix_now_s() - 3600.0, st);  // the clock went back an hour
  EXPECT_EQ(st.code, twinspin_bus_PRIOR_FROM_FUTURE) << st.text;
  EXPECT_NE(st.text.find("the clock went back"), std::string::npos) << st.text;
}

TEST_F(DaemonFaultsFiles, APriorWithEncoderTablesOutOfRangeOrANonPsdCovarianceIsRefused) {
  const DaemonConfig c = sim_config(10.0);
  LearnedSnapshot s;
  s.prior.P = StateMat::Identity() * 1e-6;
  s.encoder_b = EncoderCorrection({EncoderHarmonic{1, 0.1, 0.0}});  // 5.7 deg
  save(c, path("learned.yaml"), s);
  PriorStatus st;
  const EstimatorOptions o = startup_options(c, path("learned.yaml"), unix_now_s(), st);
  EXPECT_EQ(st.code, twinspin_bus_PRIOR_UNUSABLE) << st.text;
  EXPECT_NE(st.text.find("encoder table b: encoder harmonic amplitude beyond 2 deg"), std::string::npos) << st.text;
  EXPECT_EQ(o.encoder_b.size(), c.estimator.encoder_b.size()) << "the config's table stays";

  s.encoder_b = {};
  s.prior.P(state::kCA, state::kCB) = s.prior.P(state::kCB, state::kCA) = 2e-6;  // |correlation| 2
  save(c, path("learned.yaml"), s);
  (void)startup_options(c, path("learned.yaml"), unix_now_s(), st);
  EXPECT_EQ(st.code, twinspin_bus_PRIOR_UNUSABLE) << st.text;
  EXPECT_NE(st.text.find("not positive semi-definite"), std::string::npos) << st.text;
}
