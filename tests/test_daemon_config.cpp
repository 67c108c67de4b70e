// twinspind's configuration: the shipped files load, every error names file, line and
// key (the estimator section included), and twinspind refuses to start on a bad file.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <gtest/gtest.h>

#include "daemon/config.h"
#include "daemon/embedded_config.h"
#include "daemon/learned_state.h"
#include "fusion/units.h"
#include "tests/support/config_error.h"
#include "tests/support/daemon_runner.h"
#include "tests/support/dds_certs.h"
#include "tests/support/yaml_edit.h"

using namespace twinspin;
using namespace twinspin::daemon;

namespace {

std::string error_of(const std::string& yaml) {
  return twinspin::testing::config_error_of([&] { return parse_daemon_config(yaml, "x.yaml"); });
}

}  // namespace

TEST(DaemonConfig, ShippedFilesLoad) {
  const DaemonConfig embedded = parse_daemon_config(kEmbeddedConfig, "embedded");
  EXPECT_EQ(embedded.sensors, SensorBackendKind::kSim);
  EXPECT_EQ(embedded.dds.topic_prefix, "twinspin/");
  EXPECT_DOUBLE_EQ(embedded.publish.attitude_hz, 100.0);
  const DaemonConfig sim = load_daemon_config(fmt::format("{}/config/sim.yaml", TWINSPIN_SOURCE_DIR));
  EXPECT_EQ(describe(sim).size(), describe(embedded).size());
  // The rig's file loads on any machine (its hardware file is read and checked; the
  // devices are opened at start-up), and so does the emulated rig's
  const DaemonConfig rig = load_daemon_config(fmt::format("{}/config/twinspin.yaml", TWINSPIN_SOURCE_DIR));
  EXPECT_EQ(rig.sensors, SensorBackendKind::kHardware);
  EXPECT_EQ(rig.motor, MotorBackendKind::kHardware);
  EXPECT_EQ(rig.rig.hardware_file, fmt::format("{}/config/hardware.yaml", TWINSPIN_SOURCE_DIR));
  EXPECT_EQ(rig.rig.hardware.imu_b.driver.address, 0x69);
  const DaemonConfig emulated = load_daemon_config(fmt::format("{}/config/emulated-rig.yaml", TWINSPIN_SOURCE_DIR));
  EXPECT_EQ(emulated.sensors, SensorBackendKind::kEmulated);
  EXPECT_EQ(emulated.motor, MotorBackendKind::kEmulated);
  EXPECT_TRUE(emulated.emulated.faults.empty());
}

TEST(DaemonConfig, SimRealRigErrorsArePresetThenSingleValuesInAnyOrder) {
  // Off by default (the embedded config/sim.yaml: the thesis' model).
  const sim::SimOptions off = parse_daemon_config(kEmbeddedConfig, "embedded").sim.options;
  EXPECT_EQ(off.gyro_g_sensitivity_sigma, 0.0);
  EXPECT_EQ(off.time_offset_b, 0.0);
  EXPECT_EQ(off.table_ripple_amplitude, 0.0);
  // The preset, with a single value over it, written before or after it.
  for (const char* text :
       {"sim:\n  rig: realistic\n  time_offset_b_ms: 1.5\n", "sim:\n  time_offset_b_ms: 1.5\n  rig: realistic\n"}) {
    const DaemonConfig c = parse_daemon_config(text, "x.yaml");
    EXPECT_DOUBLE_EQ(c.sim.options.gyro_g_sensitivity_sigma, 0.05 * kDpsPerG) << text;
    EXPECT_DOUBLE_EQ(c.sim.options.time_offset_b, 1.5e-3) << text;
    EXPECT_DOUBLE_EQ(c.sim.options.table_ripple_amplitude, 0.01 * kDeg) << text;
    EXPECT_EQ(c.sim.options.table_ripple_frequency, 40.0) << text;
  }
  const DaemonConfig c = parse_daemon_config(
      "sim:\n  gyro_g_sensitivity_dpsg: 0.02\n  time_offset_b_drift_ppm: -3\n  table_ripple_deg: 0.1\n"
      "  table_ripple_hz: 12.5\n",
      "x.yaml");
  EXPECT_DOUBLE_EQ(c.sim.options.gyro_g_sensitivity_sigma, 0.02 * kDpsPerG);
  EXPECT_DOUBLE_EQ(c.sim.options.time_offset_b_drift, -3e-6);
  EXPECT_DOUBLE_EQ(c.sim.options.table_ripple_amplitude, 0.1 * kDeg);
  EXPECT_EQ(c.sim.options.table_ripple_frequency, 12.5);
  const auto lines = describe(c);
  EXPECT_NE(std::find(lines.begin(), lines.end(), "sim.table_ripple_hz = 12.5 Hz"), lines.end());
  // Bad values name the key and the line.
  EXPECT_EQ(error_of("sim:\n  rig: lab\n"), "x.yaml:2: key 'sim.rig': 'lab' is not one of: paper, realistic");
  EXPECT_EQ(error_of("sim:\n  seed: 1\n  gyro_g_sensitivity_dpsg: -1\n"),
            "x.yaml:3: key 'sim.gyro_g_sensitivity_dpsg': -1 is out of range [0, 10]");
  EXPECT_EQ(error_of("sim:\n  time_offset_b_ms: 5000\n"),
            "x.yaml:2: key 'sim.time_offset_b_ms': 5000 is out of range [-1000, 1000]");
  EXPECT_EQ(error_of("sim:\n  table_ripple_deg: 2\n"),
            "x.yaml:2: key 'sim.table_ripple_deg': 2 is out of range [0, 1]");
  EXPECT_NE(error_of("sim:\n  table_ripple_hz: 0\n").find("x.yaml:2: key 'sim.table_ripple_hz': must be > 0 Hz"),
            std::string::npos)
      << error_of("sim:\n  table_ripple_hz: 0\n");
  // Another simulated rig for the learned state: its id differs, and the id without them stays.
  const DaemonConfig plain = parse_daemon_config("sim:\n  seed: 3\n", "x.yaml");
  const DaemonConfig real = parse_daemon_config("sim:\n  seed: 3\n  rig: realistic\n", "x.yaml");
  EXPECT_NE(rig_id(real), rig_id(plain));
  EXPECT_EQ(rig_id(parse_daemon_config("sim:\n  seed: 3\n  rig: paper\n", "x.yaml")), rig_id(plain));
  // The offset must stay within 1 s over the run: the whole sim section is named.
  EXPECT_NE(error_of("sim:\n  duration_s: 86400\n  time_offset_b_drift_ppm: 100\n").find("time_offset_b"),
            std::string::npos);
}

TEST(DaemonConfig, TheEmulatedRigTakesTheGSensitivityAndRefusesTheTimeOffsetAndTheRipple) {
  const std::string dir = fmt::format("{}/config", TWINSPIN_SOURCE_DIR);
  const std::string base = twinspin::testing::slurp(dir + "/emulated-rig.yaml");
  const auto emulated = [&](const twinspin::testing::YamlEdits& edits) {
    return parse_daemon_config(twinspin::testing::edited_yaml(base, edits), "emulated-rig.yaml", dir);
  };
  // The gyros' g-sensitivity, alone or from the preset with the rest set to 0, is emulated
  EXPECT_DOUBLE_EQ(emulated({{"sim.gyro_g_sensitivity_dpsg", "0.05"}}).sim.options.gyro_g_sensitivity_sigma,
                   0.05 * kDpsPerG);
  const DaemonConfig g_only =
      emulated({{"sim.rig", "realistic"}, {"sim.time_offset_b_ms", "0"}, {"sim.table_ripple_deg", "0"}});
  EXPECT_DOUBLE_EQ(g_only.sim.options.gyro_g_sensitivity_sigma, 0.05 * kDpsPerG);
  // What it cannot emulate is refused, naming the key that asked for it (the preset's own
  // name when it came from there), not run without it
  const auto error = [&](const twinspin::testing::YamlEdits& edits) {
    return twinspin::testing::config_error_of([&] { return emulated(edits); });
  };
  for (const auto& [edits, key] : std::vector<std::pair<twinspin::testing::YamlEdits, std::string>>{
           {{{"sim.rig", "realistic"}}, "sim.rig"},
           {{{"sim.time_offset_b_ms", "2"}}, "sim.time_offset_b_ms"},
           {{{"sim.time_offset_b_drift_ppm", "1"}}, "sim.time_offset_b_drift_ppm"},
           {{{"sim.table_ripple_deg", "0.01"}}, "sim.table_ripple_deg"}}) {
    const std::string e = error(edits);
    EXPECT_NE(e.find("key '" + key + "'"), std::string::npos) << e;
    EXPECT_NE(e.find("sensors.backend: emulated does not emulate IMU B's time offset or the table ripple"),
              std::string::npos)
        << e;
  }
  EXPECT_NE(error({{"sim.rig", "realistic"}}).find("(sim.rig: realistic has both)"), std::string::npos);
  // The simulator takes them all
  EXPECT_DOUBLE_EQ(parse_daemon_config("sim:\n  rig: realistic\n", "x.yaml").sim.options.time_offset_b, 2e-3);
}

TEST(DaemonConfig, ErrorsNameFileLineAndKey) {
  EXPECT_EQ(error_of("sim:\n  rate_hz: 100\n  bogus: 1\n"), "x.yaml:3: key 'sim.bogus': unknown key");
  EXPECT_EQ(error_of("publish:\n  attitude_hz: fast\n"), "x.yaml:2: key 'publish.attitude_hz': not a number: 'fast'");
  EXPECT_EQ(error_of("sim:\n  rate_hz: 50\n"), "x.yaml:2: key 'sim.rate_hz': 50 is out of range [100, 1000]");
  EXPECT_EQ(error_of("estimator:\n  filter:\n    theta_dps2_rthz: -1\n"),
            "x.yaml:3: key 'estimator.filter.theta_dps2_rthz': -1 is out of range [0, 1]");
  EXPECT_EQ(error_of("dds:\n  shared_memory: maybe\n"),
            "x.yaml:2: key 'dds.shared_memory': 'maybe' is not one of: auto, on, off");
  EXPECT_NE(error_of("motor:\n  backend: hardware\n").find("motor.backend': hardware needs sensors.backend: hardware"),
            std::string::npos);
  EXPECT_NE(error_of("sensors:\n  backend: emulated\nmotor:\n  backend: sim\n").find("use hardware, emulated or none"),
            std::string::npos);
  // (x.yaml is in the current directory, which has no hardware.yaml)
  EXPECT_NE(error_of("sensors:\n  backend: hardware\nmotor:\n  backend: none\nrig:\n  hardware: nowhere.yaml\n")
                .find("key 'rig.hardware'"),
            std::string::npos);
  EXPECT_NE(error_of("sensors:\n  backend: emulated\nmotor:\n  backend: emulated\nemulated:\n  faults: [{name: "
                     "imu_c_nack, from_s: 1, to_s: 2}]\n")
                .find("emulated.faults[0].name"),
            std::string::npos);
  EXPECT_NE(error_of("dds:\n  domain_id: 3\n  command_domain_id: 3\n").find("dds.command_domain_id"),
            std::string::npos);
  EXPECT_NE(error_of("estimator:\n  site:\n    latitude_deg: 89.5\n").find("x.yaml:1: key 'sim': lat"),
            std::string::npos)
      << error_of("estimator:\n  site:\n    latitude_deg: 89.5\n");
  EXPECT_NE(error_of("sim:\n  dropouts: [{imu: c, from_s: 1, duration_s: 1}]\n").find("sim.dropouts[0].imu"),
            std::string::npos);
}

TEST(DaemonConfig, TheTablesSectionSetsTheLawsOfTheMotorAndOfTheSimulator) {
  using Kind = motor::ModulationLaw::Kind;
  const DaemonConfig c =
      parse_daemon_config("tables:\n  a:\n    law: constant_rate\n    rate_dps: 10\n  b:\n    phase_deg: 45\n", "x");
  EXPECT_EQ(c.tables.a.kind, Kind::kConstantRate);
  EXPECT_NEAR(c.tables.a.rate, 10.0 * kDeg, 1e-12);
  EXPECT_EQ(c.tables.b.kind, Kind::kSine);
  EXPECT_NEAR(c.tables.b.phase, 45.0 * kDeg, 1e-12);
  // The simulated tables turn by the same laws.
  EXPECT_EQ(c.sim.options.table_a.kind, Kind::kConstantRate);
  EXPECT_NEAR(c.sim.options.table_a.rate, 10.0 * kDeg, 1e-12);
  EXPECT_NEAR(c.sim.options.table_b.phase, 45.0 * kDeg, 1e-12);
  // The shipped file gives both tables the law of MODEL.md §1.
  const DaemonConfig e = parse_daemon_config(kEmbeddedConfig, "embedded");
  for (const motor::ModulationLaw* l : {&e.tables.a, &e.tables.b}) {
    EXPECT_EQ(l->kind, Kind::kSine);
    EXPECT_NEAR(l->amplitude, 90.0 * kDeg, 1e-12);
    EXPECT_NEAR(l->period, 20.0, 1e-12);
  }
  EXPECT_EQ(error_of("tables:\n  a:\n    law: wobble\n"),
            "x.yaml:3: key 'tables.a.law': 'wobble' is not one of: sine, constant_rate, stopped");
  EXPECT_EQ(error_of("tables:\n  c:\n    law: sine\n"), "x.yaml:2: key 'tables.c': unknown key");
  EXPECT_EQ(error_of("tables:\n  b:\n    period_s: 0\n"),
            "x.yaml:3: key 'tables.b.period_s': 0 is out of range [0.1, 3600]");
}

TEST(DaemonConfig, HostileYamlIsRefusedWithThePlace) {
  // Keys that are not words: a list, a mapping, null (yaml-cpp's conversion threw here).
  EXPECT_EQ(error_of("sim:\n  ? [a, b]\n  : 1\n"),
            "x.yaml:2: key 'sim': a key must be a word, not a list, a mapping or null");
  EXPECT_EQ(error_of("{a: 1}: 2\n"),
            "x.yaml:1: key '(top level)': a key must be a word, not a list, a mapping or null");
  EXPECT_EQ(error_of("publish:\n  ~: 1\n"),
            "x.yaml:2: key 'publish': a key must be a word, not a list, a mapping or null");
  // NaN, infinities and absurd magnitudes.
  EXPECT_EQ(error_of("sim:\n  time_scale: .nan\n"), "x.yaml:2: key 'sim.time_scale': nan is out of range [0, 1000]");
  EXPECT_EQ(error_of("sim:\n  duration_s: -.inf\n"),
            "x.yaml:2: key 'sim.duration_s': -inf is out of range [1, 100000000]");
  EXPECT_EQ(error_of("sim:\n  duration_s: 1e999\n"), "x.yaml:2: key 'sim.duration_s': not a number: '1e999'");
  EXPECT_EQ(error_of("dds:\n  domain_id: 99999999999999999999\n"),
            "x.yaml:2: key 'dds.domain_id': not a whole number: '99999999999999999999'");
}

TEST(DaemonConfig, SimulatedGnssKeysAreReadAndChecked) {
  const DaemonConfig c = parse_daemon_config(
      "sim:\n  gnss_rate_hz: 2\n  gnss_velocity_sigma_mps: 0.2\n  gnss_position_sigma_m: 3\n"
      "  gnss_outages_s: [[10, 20], [30, 35]]\n  gnss_outlier_probability: 0.01\n",
      "x");
  EXPECT_DOUBLE_EQ(c.sim.gnss.rate_hz, 2.0);
  EXPECT_DOUBLE_EQ(c.sim.gnss.sigma_v, 0.2);
  EXPECT_DOUBLE_EQ(c.sim.gnss.sigma_p, 3.0);
  ASSERT_EQ(c.sim.gnss.outages.size(), 2u);
  EXPECT_DOUBLE_EQ(c.sim.gnss.outages[1].second, 35.0);
  EXPECT_DOUBLE_EQ(c.sim.gnss.outlier_probability, 0.01);
  EXPECT_DOUBLE_EQ(parse_daemon_config("sim:\n  seed: 2\n", "x").sim.gnss.rate_hz, 0.0);     // off unless set
  EXPECT_DOUBLE_EQ(parse_daemon_config(kEmbeddedConfig, "embedded").sim.gnss.rate_hz, 5.0);  // config/sim.yaml
  EXPECT_EQ(error_of("sim:\n  gnss_rate_hz: 50\n"), "x.yaml:2: key 'sim.gnss_rate_hz': 50 is out of range [0, 20]");
  EXPECT_NE(error_of("sim:\n  gnss_velocity_sigma_mps: 0\n").find("x.yaml:2: key 'sim.gnss_velocity_sigma_mps'"),
            std::string::npos);
  EXPECT_NE(error_of("sim:\n  gnss_outages_s: [[20, 10]]\n").find("x.yaml:2: key 'sim.gnss_outages_s[0]'"),
            std::string::npos)
      << error_of("sim:\n  gnss_outages_s: [[20, 10]]\n");
  EXPECT_NE(error_of("sim:\n  gnss_outages_s: [5]\n").find("sim.gnss_outages_s[0]"), std::string::npos);
  EXPECT_NE(error_of("sim:\n  gnss_outlier_probability: 2\n").find("sim.gnss_outlier_probability"), std::string::npos);
}

TEST(DaemonConfig, StateCalibrationAndSimulatedEncoderKeysAreChecked) {
  const DaemonConfig c = parse_daemon_config(
      "sim:\n  encoder_harmonics_a_deg: [[1, 0.25, -0.1], [2, 0.1, 0.05]]\nstate:\n  file: /tmp/s.yaml\n"
      "  max_age_h: 2\n  rig_id: rig-7\ncalibration:\n  encoders:\n    duration_s: 300\n    rate_dps: 30\n",
      "x");
  ASSERT_EQ(c.sim.options.encoder_harmonics_a.size(), 2u);
  EXPECT_NEAR(c.sim.options.encoder_harmonics_a[0].a, 0.25 * kDeg, 1e-15);
  EXPECT_EQ(c.state.file, "/tmp/s.yaml");
  EXPECT_DOUBLE_EQ(c.state.max_age_s, 7200.0);
  EXPECT_EQ(c.state.rig_id, "rig-7");
  EXPECT_DOUBLE_EQ(c.calibration.duration_s, 300.0);
  EXPECT_NEAR(c.calibration.rate, 30.0 * kDeg, 1e-15);
  EXPECT_EQ(error_of("state:\n  max_age_h: -1\n"), "x.yaml:2: key 'state.max_age_h': -1 is out of range [0, 87600]");
  EXPECT_EQ(error_of("state:\n  saving: yes\n"), "x.yaml:2: key 'state.saving': unknown key");
  EXPECT_NE(error_of("state:\n  rig_id: \"a b\"\n").find("x.yaml:2: key 'state.rig_id': 'a b': only letters"),
            std::string::npos);
  EXPECT_EQ(error_of("calibration:\n  encoders:\n    rate_dps: 500\n"),
            "x.yaml:3: key 'calibration.encoders.rate_dps': 500 is out of range [1, 360]");
  EXPECT_NE(error_of("calibration:\n  encoders:\n    duration_s: 20\n    rate_dps: 36\n")
                .find("x.yaml:2: key 'calibration.encoders': duration_s x rate_dps gives 2 revolutions"),
            std::string::npos)
      << error_of("calibration:\n  encoders:\n    duration_s: 20\n    rate_dps: 36\n");
  EXPECT_EQ(error_of("sim:\n  encoder_harmonics_b_deg: [[0, 0.1, 0.1]]\n"),
            "x.yaml:2: key 'sim.encoder_harmonics_b_deg': 0 is out of range [1, 64]");
}

TEST(DaemonConfig, EstimatorSectionReachesTheEstimatorOptions) {
  const DaemonConfig c = parse_daemon_config("estimator:\n  site:\n    latitude_deg: 45\n    heading_deg: 30\n", "x");
  EXPECT_NEAR(c.estimator.latitude, 45.0 * kDeg, 1e-15);
  EXPECT_NEAR(c.estimator.initial_heading, 30.0 * kDeg, 1e-15);
  EXPECT_NEAR(c.sim.options.lat, 45.0 * kDeg, 1e-15);  // the simulated rig stands at the site
}

class DaemonConfigTool : public twinspin::testing::DaemonTest {};

TEST_F(DaemonConfigTool, BadConfigRefusesToStartWithTheMessage) {
  const std::string bad = path("bad.yaml");
  std::ofstream(bad) << "sim:\n  time_scale: 0\n  rate_hz: 5000\n";
  start_daemon(bad);
  EXPECT_EQ(daemon_.wait(10.0), 2);
  EXPECT_NE(daemon_log().find("bad.yaml:3: key 'sim.rate_hz': 5000 is out of range [100, 1000]"), std::string::npos)
      << daemon_log();

  const auto check = [&](const std::string& file) {
    return std::system(
        fmt::format("'{}' --check-config '{}' >/dev/null 2>'{}'", TWINSPIN_DAEMON_PATH, file, path("check.err"))
            .c_str());
  };
  EXPECT_EQ(WEXITSTATUS(check(bad)), 2);
  // config/sim.yaml next to its DDS Security files (dds.security.dir: dds-certs) is valid
  const std::string good = path("sim.yaml");
  std::filesystem::copy_file(fmt::format("{}/config/sim.yaml", TWINSPIN_SOURCE_DIR), good);
  ASSERT_TRUE(twinspin::testing::make_dds_certs(path("dds-certs")));
  EXPECT_EQ(WEXITSTATUS(check(good)), 0) << twinspin::testing::slurp(path("check.err"));
  // so is the rig's config/twinspin.yaml next to its hardware.yaml, on a machine without
  // the rig's devices (the check reads the files; opening the devices is the start's job)
  for (const char* f : {"twinspin.yaml", "hardware.yaml"})
    std::filesystem::copy_file(fmt::format("{}/config/{}", TWINSPIN_SOURCE_DIR, f), path(f));
  EXPECT_EQ(WEXITSTATUS(check(path("twinspin.yaml"))), 0) << twinspin::testing::slurp(path("check.err"));
  // a missing key file: --check-config and the start refuse it, naming the key and the file
  std::filesystem::remove(path("dds-certs/twinspind_key.pem"));
  EXPECT_EQ(WEXITSTATUS(check(good)), 2);
  const std::string missing =
      fmt::format("dds.security.private_key: cannot read '{}': No such file", path("dds-certs/twinspind_key.pem"));
  EXPECT_NE(twinspin::testing::slurp(path("check.err")).find(missing), std::string::npos)
      << twinspin::testing::slurp(path("check.err"));
  start_daemon(good);
  EXPECT_EQ(daemon_.wait(10.0), 2);
  EXPECT_NE(daemon_log().find(missing), std::string::npos) << daemon_log();
}

TEST(DaemonConfig, SecurityCommandAndGnssInputKeysAreReadAndChecked) {
  // Relative paths resolve against dds.security.dir, which resolves against the base directory.
  DaemonConfig c = parse_daemon_config(
      "dds:\n  security:\n    dir: certs\n    governance: /etc/g.p7s\n    ctl_private_key: ../k.pem\n", "x",
      "/srv/rig");
  const bus::SecurityOptions& s = c.dds.security;
  EXPECT_TRUE(s.enabled);
  EXPECT_EQ(s.identity_ca, "/srv/rig/certs/ca.pem");
  EXPECT_EQ(s.governance, "/etc/g.p7s");
  EXPECT_EQ(s.daemon.certificate, "/srv/rig/certs/twinspind.pem");
  EXPECT_EQ(s.daemon.permissions, "/srv/rig/certs/twinspind_permissions.p7s");
  EXPECT_EQ(s.ctl.certificate, "/srv/rig/certs/twinspinctl.pem");
  EXPECT_EQ(s.ctl.private_key, "/srv/rig/k.pem");
  // load_daemon_config: against the file's directory; the embedded config: the source's config/
  EXPECT_EQ(load_daemon_config(fmt::format("{}/config/sim.yaml", TWINSPIN_SOURCE_DIR)).dds.security.daemon.certificate,
            fmt::format("{}/config/dds-certs/twinspind.pem", TWINSPIN_SOURCE_DIR));
  EXPECT_EQ(embedded_daemon_config().dds.security.ctl.permissions,
            fmt::format("{}/config/dds-certs/twinspinctl_permissions.p7s", TWINSPIN_SOURCE_DIR));
  EXPECT_FALSE(parse_daemon_config("dds:\n  security:\n    enabled: false\n", "x").dds.security.enabled);
  EXPECT_TRUE(parse_daemon_config("publish:\n  samples: false\n", "x").dds.security.enabled);  // on by default
  EXPECT_EQ(error_of("dds:\n  security:\n    enabled: maybe\n").find("x.yaml:3: key 'dds.security.enabled'"), 0u);
  EXPECT_EQ(error_of("dds:\n  security:\n    keyfile: a.pem\n"), "x.yaml:3: key 'dds.security.keyfile': unknown key");
  EXPECT_NE(error_of("dds:\n  security:\n    private_key: \"\"\n").find("x.yaml:3: key 'dds.security.private_key'"),
            std::string::npos);
  // commands: and gnss_input:
  c = parse_daemon_config(
      "commands:\n  rate_hz: 2\n  burst: 4\n  remembered: 10\ngnss_input:\n  max_future_s: 0.2\n"
      "  max_age_s: 3\n  max_speed_mps: 50\n",
      "x");
  EXPECT_DOUBLE_EQ(c.commands.rate_hz, 2.0);
  EXPECT_DOUBLE_EQ(c.commands.burst, 4.0);
  EXPECT_EQ(c.commands.remembered, 10u);
  EXPECT_DOUBLE_EQ(c.gnss_input.max_future_s, 0.2);
  EXPECT_DOUBLE_EQ(c.gnss_input.max_age_s, 3.0);
  EXPECT_DOUBLE_EQ(c.gnss_input.max_speed_mps, 50.0);
  EXPECT_EQ(error_of("commands:\n  rate_hz: 0\n"), "x.yaml:2: key 'commands.rate_hz': 0 is out of range [0.01, 1000]");
  EXPECT_EQ(error_of("gnss_input:\n  max_speed_mps: -1\n"),
            "x.yaml:2: key 'gnss_input.max_speed_mps': -1 is out of range [0.1, 10000]");
  EXPECT_EQ(error_of("gnss_input:\n  max_future: 1\n"), "x.yaml:2: key 'gnss_input.max_future': unknown key");
}

TEST_F(DaemonConfigTool, CheckConfigRefusesHostileFilesWithExit2AndThePlace) {
  // GIVEN a non-scalar key, a file of 2 MiB (one comment line) and a directory
  const std::string list_key = path("list_key.yaml"), huge = path("huge.yaml"), dir = path("a_directory");
  std::ofstream(list_key) << "publish:\n  attitude_hz: 10\n  [x, y]: 1\n";
  std::ofstream(huge) << "# " << std::string(2 << 20, 'x') << "\n";
  std::filesystem::create_directories(dir);
  // WHEN twinspind checks each
  const auto check = [](const std::string& file, std::string& out) {
    out.clear();
    FILE* p = popen(fmt::format("'{}' --check-config '{}' 2>&1", TWINSPIN_DAEMON_PATH, file).c_str(), "r");
    char buf[4096];
    for (std::size_t n = 0; (n = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
    const int status = pclose(p);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  };
  std::string out;
  // THEN each exits 2 (no core dump) naming the file, and the line and key where there is one
  EXPECT_EQ(check(list_key, out), 2) << out;
  EXPECT_NE(out.find("list_key.yaml:3: key 'publish': a key must be a word"), std::string::npos) << out;
  EXPECT_EQ(check(huge, out), 2) << out.substr(0, 200);
  EXPECT_NE(out.find("huge.yaml: larger than 1048576 bytes: not a configuration file"), std::string::npos)
      << out.substr(0, 200);
  EXPECT_EQ(check(dir, out), 2) << out;
  EXPECT_NE(out.find("a_directory: is a directory, not a configuration file"), std::string::npos) << out;
}

TEST(DaemonConfig, RosKeysAreReadAndChecked) {
  // On by default (config/sim.yaml and without the section), at 100 Hz, frame imu_link
  for (const DaemonConfig& c : {parse_daemon_config(kEmbeddedConfig, "embedded"), parse_daemon_config("{}", "x")}) {
    EXPECT_TRUE(c.publish.ros.enabled);
    EXPECT_DOUBLE_EQ(c.publish.ros.imu_hz, 100.0);
    EXPECT_EQ(c.publish.ros.frame_id, "imu_link");
    EXPECT_TRUE(c.publish.ros.diagnostics);
  }
  const DaemonConfig c = parse_daemon_config("ros:\n  enabled: false\n  imu_hz: 50\n  frame_id: base_imu\n", "x");
  EXPECT_FALSE(c.publish.ros.enabled);
  EXPECT_DOUBLE_EQ(c.publish.ros.imu_hz, 50.0);
  EXPECT_EQ(c.publish.ros.frame_id, "base_imu");
  EXPECT_EQ(error_of("ros:\n  imu_hz: 0\n"), "x.yaml:2: key 'ros.imu_hz': 0 is out of range [0.1, 1000]");
  EXPECT_EQ(error_of("ros:\n  enable: true\n"), "x.yaml:2: key 'ros.enable': unknown key");
  EXPECT_FALSE(parse_daemon_config("ros:\n  diagnostics: false\n", "x").publish.ros.diagnostics);
  EXPECT_NE(error_of("ros:\n  frame_id: \"\"\n").find("x.yaml:2: key 'ros.frame_id'"), std::string::npos)
      << error_of("ros:\n  frame_id: \"\"\n");
}

TEST(DaemonConfig, GnssSourceAndGpsdKeysAreReadAndChecked) {
  // Shipped: the simulator's receiver in sim.yaml, gpsd on the rig
  EXPECT_EQ(parse_daemon_config(kEmbeddedConfig, "embedded").gnss.source, GnssSourceKind::kSim);
  // Without the key: sim with the simulator, bus with a replay
  EXPECT_EQ(parse_daemon_config("sim:\n  seed: 2\n", "x").gnss.source, GnssSourceKind::kSim);
  EXPECT_EQ(parse_daemon_config("sensors:\n  backend: replay\nreplay:\n  file: a.samples.csv\n", "x").gnss.source,
            GnssSourceKind::kBus);
  const DaemonConfig c = parse_daemon_config(
      "gnss:\n  source: gpsd\n  gpsd:\n    host: ::1\n    port: 3000\n    latency_s: 0.2\n"
      "    max_clock_offset_s: 0.5\n    reconnect_s: 2\nestimator:\n  gnss:\n    default_sigma_v_mps: 0.4\n",
      "x");
  EXPECT_EQ(c.gnss.source, GnssSourceKind::kGpsd);
  EXPECT_EQ(c.gnss.gpsd.host, "::1");
  EXPECT_EQ(c.gnss.gpsd.port, "3000");
  EXPECT_DOUBLE_EQ(c.gnss.gpsd.latency_s, 0.2);
  EXPECT_DOUBLE_EQ(c.gnss.gpsd.max_clock_offset_s, 0.5);
  EXPECT_DOUBLE_EQ(c.gnss.gpsd.reconnect_s, 2.0);
  EXPECT_DOUBLE_EQ(c.gnss.gpsd.sigma_velocity_mps, 0.4);  // the estimator's sigma for fixes without one
  EXPECT_EQ(error_of("gnss:\n  source: glonass\n"),
            "x.yaml:2: key 'gnss.source': 'glonass' is not one of: gpsd, bus, sim, none");
  EXPECT_EQ(error_of("gnss:\n  gpsd:\n    port: 70000\n"),
            "x.yaml:3: key 'gnss.gpsd.port': 70000 is out of range [1, 65535]");
  EXPECT_NE(error_of("sensors:\n  backend: replay\nreplay:\n  file: a.csv\ngnss:\n  source: sim\n")
                .find("key 'gnss.source': sim needs sensors.backend: sim"),
            std::string::npos)
      << error_of("sensors:\n  backend: replay\nreplay:\n  file: a.csv\ngnss:\n  source: sim\n");
}
