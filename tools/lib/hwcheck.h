// The checks of twinspin-hwcheck: probe both IMUs, read them for a while, turn each table
// a revolution and compare its encoder with the step count. Each check is one item with
// pass/fail and a line for people; the tool prints them as a table or as JSON.
#pragma once

#include <string>
#include <vector>

#include "sensors/hw/hardware_config.h"
#include "sensors/hw/hw_backend.h"

namespace twinspin::tools {

struct CheckItem {
  std::string name;  // "imu_a.probe", "table_b.encoder_vs_steps", ...
  bool pass = false;
  std::string detail;
};

struct HwCheckOptions {
  bool imus = true;
  bool tables = true;
  double imu_seconds = 1.0;               // s of data read from each IMU
  double revolution_seconds = 4.0;        // s for each table's revolution
  double encoder_tolerance_counts = 8.0;  // encoder vs steps, counts
  double rate_tolerance = 0.1;            // measured sample rate vs nominal, relative
  double gravity_tolerance = 0.1;         // |acc| vs 1 g, relative
  double max_gyro_offset_dps = 20.0;      // zero-rate offset limit (product specification ±20 deg/s)
};

std::vector<CheckItem> run_hwcheck(hw::HwBackend& hw, const hw::HardwareConfig& config, const HwCheckOptions& options);

std::string format_check_table(const std::vector<CheckItem>& items);
std::string format_check_json(const std::vector<CheckItem>& items, const std::string& backend);

}  // namespace twinspin::tools
