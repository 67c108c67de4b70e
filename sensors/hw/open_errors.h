// What to do when the rig's devices cannot be opened: the I2C bus and GPIO chip errors of
// open_rig() (hw_backend.h) with the device they name and what is missing — the group
// (systemd/60-twinspin.rules gives i2c-dev to `i2c`, gpiochips to `gpio`), the device
// (i2c-dev not loaded, the bus not enabled, another chip name), or a line held by another
// program.
#pragma once

#include <exception>
#include <string>

namespace twinspin::hw {

/// e.what() followed by the likely cause and the remedy, e.g. "cannot open I2C bus
/// /dev/i2c-1: Permission denied — the daemon's user needs the group i2c ...".
std::string explain_open_failure(const std::exception& e);

/// An IMU that does not answer at start: the bus and address, and the wiring to check.
std::string explain_absent_imu(const std::string& name, const std::string& bus, unsigned address,
                               const std::string& why);

}  // namespace twinspin::hw
