// Helpers for the daemon's end-to-end tests: a RouDi of the test's own (started with
// config/roudi.toml, always stopped with SIGTERM so it cleans up), twinspind as a child
// process (stopped with SIGTERM, killed only if it does not exit), and a configuration
// derived from config/sim.yaml with the test's own domain ids and topic prefix, so tests
// running in parallel do not see each other's topics, and DDS Security files of its own.
//
// iceoryx 2.0 has one RouDi per machine: every test that starts or needs its absence
// holds the ctest RESOURCE_LOCK "roudi" (tests/CMakeLists.txt, test_daemon_*).
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/statvfs.h>

#include "daemon/bus/transport.h"
#include "fusion/frames.h"
#include "tests/support/dds_certs.h"
#include "tests/support/eventually.h"
#include "tests/support/tool_runner.h"
#include "tests/support/yaml_edit.h"
#include "tools/lib/child_process.h"

#ifndef TWINSPIN_DAEMON_PATH
#error "TWINSPIN_DAEMON_PATH must be defined (tests/CMakeLists.txt)"
#endif

namespace twinspin::testing {

using tools::Child;

/// The worst attitude errors of published attitudes (`echo attitude --json` lines) in mode
/// autonomous against truth(t) (an Euler at sample time t), rad.
struct AutonomousErrors {
  std::size_t checked = 0;
  double tilt = 0.0;     // the larger of the pitch and roll errors
  double heading = 0.0;  // wrapped
};
template <class Truth>
AutonomousErrors autonomous_errors(const std::vector<std::string>& lines, Truth&& truth) {
  AutonomousErrors e;
  for (const auto& line : lines) {
    if (json_text(line, "mode") != "autonomous") continue;
    const Euler t = truth(json_value(line, "t"));
    e.tilt =
        std::max({e.tilt, std::abs(json_value(line, "pitch") - t.pitch), std::abs(json_value(line, "roll") - t.roll)});
    e.heading = std::max(e.heading, std::abs(wrap_pi(json_value(line, "heading") - t.heading)));
    ++e.checked;
  }
  return e;
}

/// Fixture: a temp dir (ToolTest), the test's own domain ids and prefix, RouDi and
/// twinspind on demand.
class DaemonTest : public ToolTest {
 protected:
  void SetUp() override {
    ToolTest::SetUp();
    domain_ = 2 + 2 * static_cast<int>(::getpid() % 100);
    // fmt rather than "t" + ...: GCC 12 warns falsely (-Wrestrict) on string concatenation.
    prefix_ = fmt::format("t{}/", ::getpid());
  }
  void TearDown() override {
    daemon_.stop(10.0);
    stop_roudi();
    ToolTest::TearDown();
  }

  void start_roudi() {
    ASSERT_FALSE(bus::roudi_running()) << "a RouDi is already running on this machine; these tests start their own";
    // RouDi reserves ~68 MB in /dev/shm (iceoryx_mgmt is sized at iceoryx's build time);
    // a container's default 64 MB /dev/shm is too small (docker run --shm-size=256m).
    struct statvfs shm {};
    ASSERT_EQ(::statvfs("/dev/shm", &shm), 0);
    ASSERT_GT(static_cast<double>(shm.f_bavail) * static_cast<double>(shm.f_frsize), 80e6)
        << "/dev/shm has less than 80 MB free: RouDi cannot reserve its shared memory";
    roudi_ = Child({"/usr/bin/iox-roudi", "-c", fmt::format("{}/config/roudi.toml", TWINSPIN_SOURCE_DIR)},
                   path("roudi.out"), path("roudi.err"));
    ASSERT_TRUE(eventually(10.0, [] { return bus::roudi_running(); })) << slurp(path("roudi.err"));
  }
  void stop_roudi() {
    if (roudi_.pid() > 0) {
      EXPECT_EQ(roudi_.stop(10.0), 0) << "RouDi did not stop cleanly";
    }
  }

  /// config/sim.yaml (or another file of config/: `source`) with this test's domain ids and
  /// prefix, then `edits` applied: each sets the value at a key path (yaml_edit.h).
  std::string write_config(const YamlEdits& edits, const std::string& name = "daemon.yaml",
                           const std::string& source = "sim.yaml") {
    return write_config_text(edits, name, slurp(fmt::format("{}/config/{}", TWINSPIN_SOURCE_DIR, source)));
  }
  /// The same from the YAML text `base`.
  std::string write_config_text(const YamlEdits& edits, const std::string& name, const std::string& base) {
    YamlEdits all = {{"dds.domain_id", std::to_string(domain_)},
                     {"dds.command_domain_id", std::to_string(domain_ + 1)},
                     {"dds.topic_prefix", prefix_},
                     // The learned state in the test's own directory (never /var/lib/twinspin).
                     {"state.file", path("learned.yaml")},
                     // A bank of 4, not the shipped 16: the fusion thread must keep up in real
                     // time (up to 500 Hz, or 5x real time) in the ASan build on a loaded 2-core
                     // machine, where the bank's step costs ~5x its Release time. The bank is
                     // tested in test_grid_bank; the soak runs the shipped 16 (virtual clock).
                     {"estimator.bank.size", "4"}};
    all.insert(all.end(), edits.begin(), edits.end());
    const std::string text = edited_yaml(base, all);
    // The command domain's security files next to it (dds.security.dir: dds-certs).
    EXPECT_TRUE(make_dds_certs(path("dds-certs")));
    const std::string p = path(name);
    std::ofstream(p) << text;
    return p;
  }

  void start_daemon(const std::string& config) {
    daemon_ = Child({TWINSPIN_DAEMON_PATH, "--config", config}, path("daemon.out"), path("daemon.err"));
  }
  std::string daemon_log() const { return slurp(path("daemon.err")); }
  /// Waits until the daemon logged "ready".
  bool daemon_ready(double timeout_s) { return daemon_logged("ready: sensors and filter running", timeout_s); }

  /// twinspinctl with the config; exit code, stdout, stderr. Without a --timeout in `args`
  /// it waits up to 30 s for the daemon (a busy machine may need more than the default 5).
  int ctl(const std::string& config, const std::string& args, std::string& out, std::string& err) const {
    const char* timeout = args.find("--timeout") == std::string::npos ? "--timeout 30 " : "";
    return run("twinspinctl", fmt::format("--config '{}' {}{}", config, timeout, args), out, err);
  }
  /// `twinspinctl echo TOPIC --json [more]` as a child process writing to NAME.out/.err.
  Child echo(const std::string& config, const std::string& topic, const std::string& name,
             const std::vector<std::string>& more = {}) const {
    std::vector<std::string> argv = {
        tool_path("twinspinctl").string(), "--config", config, "--timeout", "60", "echo", topic, "--json"};
    argv.insert(argv.end(), more.begin(), more.end());
    return Child(argv, path(name + ".out"), path(name + ".err"));
  }
  /// The simulator end-to-end test's run: the paper scenario on a virtual clock, 30 s
  /// still, attitude at 10 Hz of sample time, the sensors started by the first reader.
  /// A 500 Hz still run in real time whose sensors wait for a recorder's three readers
  /// (samples, fixes, Health), on the given dds.shared_memory.
  static YamlEdits recorded_run_edits(const std::string& shared_memory) {
    return {{"sim.time_scale", "1"},
            {"sim.rate_hz", "500"},
            {"sim.scenario", "still"},
            {"dds.shared_memory", shared_memory},
            {"publish.start_after_readers", "3"}};
  }
  static YamlEdits paper_run_edits() {
    return {{"sim.time_scale", "0"},       {"sim.duration_s", "100000"}, {"sim.still_s", "30"},
            {"publish.attitude_hz", "10"}, {"publish.samples", "false"}, {"publish.start_after_readers", "1"}};
  }
  /// Starts the daemon on `config` with a subscriber of `count` attitudes (the sensors
  /// start once it is matched) and waits for them; the lines are in echo.out.
  void run_for_attitudes(const std::string& config, int count) {
    Child attitudes = echo(config, "attitude", "echo", {"--count", std::to_string(count)});
    start_daemon(config);
    ASSERT_TRUE(daemon_ready(60.0)) << daemon_log();
    ASSERT_EQ(attitudes.wait(180.0), 0) << slurp(path("echo.err"));
  }

  /// SIGTERM while a subscriber watches the health: the daemon exits 0, its log says the
  /// tables stopped, and its last Health, written on the way out, says so.
  void expect_sigterm_stops_the_tables(const std::string& config) {
    Child health = echo(config, "health", "health");
    ASSERT_TRUE(eventually(60.0, [&] { return !slurp(path("health.out")).empty(); }));
    EXPECT_EQ(daemon_.stop(30.0), 0) << daemon_log();
    EXPECT_NE(daemon_log().find("motor: tables stopped"), std::string::npos) << daemon_log();
    EXPECT_TRUE(eventually(30.0, [&] {
      const auto lines = lines_of(slurp(path("health.out")));
      return !lines.empty() && lines.back().find(R"("motor": {"state": "stopped")") != std::string::npos;
    })) << slurp(path("health.out"));
    health.stop(10.0);
  }

  /// Waits until the daemon's log contains `text`.
  bool daemon_logged(const std::string& text, double timeout_s) {
    return eventually(timeout_s, [&] { return daemon_log().find(text) != std::string::npos; });
  }

  int domain_ = 0;
  std::string prefix_;
  Child roudi_;
  Child daemon_;
};

}  // namespace twinspin::testing
