// The daemon's settings for the rig and for the emulated rig: the `rig:` section (the
// hardware file with the wiring, the stall retry, the sensor thread's real-time priority)
// and the `emulated:` section (where the emulated tables start, a schedule of named faults
// on the run's time). The hardware file (config/hardware.yaml) is loaded and checked with
// the configuration, so --check-config checks it too; opening the devices is start-up's job.
#pragma once

#include <array>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "config/yaml_fields.h"
#include "fusion/units.h"
#include "sensors/hw/hardware_config.h"

namespace twinspin::daemon {

/// One named fault of the emulated rig (sensors/hw/emulated_hw.h scheduled_faults()), on
/// from from_s to to_s of the run's time.
struct ScheduledFault {
  std::string name;
  double from_s = 0.0;
  double to_s = 0.0;
};

struct RigConfig {
  std::string hardware_file = "hardware.yaml";  // relative to the config file's directory until resolved
  hw::HardwareConfig hardware;                  // loaded from hardware_file when a rig backend is chosen
  double stall_retry_s = 10.0;                  // a stalled table is started again after this (0: never)
  int realtime_priority = 50;                   // SCHED_FIFO priority of the sensor thread on the rig (0: none)
};

struct EmulatedConfig {
  std::array<double, 2> table_start = {-20.0 * kDeg, -35.0 * kDeg};  // rad, true angles before the index
  std::vector<ScheduledFault> faults;
};

/// Their keys are in the daemon's field table (daemon/config.cpp).

/// Loads the hardware file (resolved against base_dir) into r.hardware; ConfigError
/// naming the file, line and key when it is wrong or cannot be read.
void load_rig_hardware(RigConfig& r, const std::string& base_dir);

}  // namespace twinspin::daemon
