// twinspin-hwcheck: check the rig's hardware — probe both IMUs, read them, turn each
// table one revolution and compare its encoder with the step count — and print pass/fail
// per item.
//
//   twinspin-hwcheck [--config config/hardware.yaml] [--emulate [--emulate-fault NAME]...]
//                    [--imu-seconds S] [--revolution-seconds S] [--no-tables] [--json]
//
// Exit codes: 0 every check passed; 1 some check failed; 2 the hardware could not be
// opened (no bus, no GPIO chip, lines busy) or bad usage / a bad configuration file.
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/guarded_main.h"
#include "config/hardware_config.h"
#include "sensors/hw/hw_backend.h"
#include "tools/lib/hwcheck.h"

namespace {

constexpr int kExitPass = 0;
constexpr int kExitFail = 1;
constexpr int kExitCannotOpen = 2;

int run(int argc, char** argv) {
  std::string faults_help = "with --emulate: a fault to give the emulated rig (repeatable):";
  for (const auto& f : twinspin::hw::emulated_faults()) faults_help += " " + f;
  CLI::App app{
      "Checks the twinspin rig's hardware: probes IMU A and B on the I2C bus (WHO_AM_I),\n"
      "reads each for --imu-seconds (sample rate in Hz against the configured rate, |acc| in\n"
      "m/s^2 against 1 g, |gyro| in deg/s against the +-20 deg/s zero-rate offset limit),\n"
      "turns each table one revolution in --revolution-seconds and compares the encoder's\n"
      "counts with the steps sent (tolerance in encoder counts) and the index pulse.\n"
      "The tables turn: keep the rig clear. --emulate runs the same checks against the\n"
      "emulated rig (register-level MPU6050s, simulated tables and encoders).\n"
      "Exit codes: 0 all checks pass, 1 some fail, 2 the hardware cannot be opened or bad\n"
      "usage / bad configuration file.",
      "twinspin-hwcheck"};
  std::string config_path;
  bool emulate = false, json = false, no_tables = false, no_imus = false;
  std::vector<std::string> faults;
  twinspin::tools::HwCheckOptions o;
  app.add_option("--config", config_path, "hardware configuration (config/hardware.yaml); default: built-in wiring")
      ->check(CLI::ExistingFile);
  app.add_flag("--emulate", emulate, "check the emulated rig instead of the hardware");
  app.add_option("--emulate-fault", faults, faults_help)->check(CLI::IsMember(twinspin::hw::emulated_faults()));
  app.add_option("--imu-seconds", o.imu_seconds, "seconds of IMU data to read, s")->check(CLI::Range(0.1, 600.0));
  app.add_option("--revolution-seconds", o.revolution_seconds, "time for each table's revolution, s")
      ->check(CLI::Range(0.5, 600.0));
  app.add_option("--encoder-tolerance", o.encoder_tolerance_counts, "encoder vs step count tolerance, encoder counts")
      ->check(CLI::Range(0.0, 1e6));
  app.add_flag("--no-tables", no_tables, "do not turn the tables");
  app.add_flag("--no-imus", no_imus, "do not check the IMUs");
  app.add_flag("--json", json, "print one JSON object instead of the table");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitPass : kExitCannotOpen;
  }
  if (!faults.empty() && !emulate) {
    std::fprintf(stderr, "twinspin-hwcheck: --emulate-fault needs --emulate\n");
    return kExitCannotOpen;
  }
  o.tables = !no_tables;
  o.imus = !no_imus;

  twinspin::hw::HardwareConfig config;
  try {
    if (!config_path.empty()) config = twinspin::config::load_hardware_config(config_path);
  } catch (const twinspin::config::ConfigError& e) {
    std::fprintf(stderr, "twinspin-hwcheck: %s\n", e.what());
    return kExitCannotOpen;
  }
  std::unique_ptr<twinspin::hw::HwBackend> hw;
  try {
    hw = emulate ? twinspin::hw::open_emulated(config, std::set<std::string>(faults.begin(), faults.end()))
                 : twinspin::hw::open_rig(config);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "twinspin-hwcheck: cannot open the hardware: %s\n", e.what());
    return kExitCannotOpen;
  }
  const auto items = twinspin::tools::run_hwcheck(*hw, config, o);
  std::fputs(json ? twinspin::tools::format_check_json(items, hw->kind()).c_str()
                  : twinspin::tools::format_check_table(items).c_str(),
             stdout);
  for (const auto& i : items)
    if (!i.pass) return kExitFail;
  return kExitPass;
}

}  // namespace

int main(int argc, char** argv) { return twinspin::guarded_main("twinspin-hwcheck", run, argc, argv); }
