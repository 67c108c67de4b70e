// The hardware's YAML configuration (config/hardware.yaml): bus and GPIO wiring, IMU
// settings and mounting, encoders, stepper timing and the tables' limits. Every key is
// checked — unknown key, wrong type or out-of-range value raises ConfigError naming file,
// line and key — and a GPIO line used twice is refused. Degrees live only in the file.
#pragma once

#include <string>
#include <vector>

#include "config/yaml_fields.h"
#include "sensors/hw/hardware_config.h"

namespace twinspin::config {

hw::HardwareConfig load_hardware_config(const std::string& path, const hw::HardwareConfig& base = {});
/// The same from YAML text (`file` names it in messages).
hw::HardwareConfig parse_hardware_config(const std::string& yaml_text, const std::string& file,
                                         hw::HardwareConfig base = {});
/// Every resolved value with its unit, one "key = value unit" line each.
std::vector<std::string> describe(const hw::HardwareConfig& c);

}  // namespace twinspin::config
