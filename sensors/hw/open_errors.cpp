#include "sensors/hw/open_errors.h"

#include <fmt/format.h>

namespace twinspin::hw {

namespace {

bool has(const std::string& text, const char* part) { return text.find(part) != std::string::npos; }

}  // namespace

std::string explain_open_failure(const std::exception& e) {
  const std::string what = e.what();
  const bool i2c = has(what, "I2C") || has(what, "i2c");
  const char* group = i2c ? "i2c" : "gpio";
  if (has(what, "Permission denied") || has(what, "Operation not permitted")) {
    return fmt::format(
        "{}: permission denied: the daemon's user needs the group {} (systemd/60-twinspin.rules sets it on the "
        "device; twinspin.sysusers.conf adds twinspin to it) and the unit must allow the device class "
        "(DeviceAllow=char-{})",
        what, group, i2c ? "i2c" : "gpiochip");
  }
  if (has(what, "No such file") || has(what, "No such device")) {
    return fmt::format(
        "{}: the device does not exist: {}", what,
        i2c ? "load i2c-dev and enable the bus (Raspberry Pi: dtparam=i2c_arm=on), or set i2c_bus in hardware.yaml"
            : "check gpio_chip in hardware.yaml (gpiodetect lists the chips)");
  }
  if (has(what, "Device or resource busy")) {
    return fmt::format("{}: the line is held by another program (gpioinfo shows its consumer): stop it", what);
  }
  return what;
}

std::string explain_absent_imu(const std::string& name, const std::string& bus, unsigned address,
                               const std::string& why) {
  return fmt::format(
      "{} (address 0x{:02x} on {}) does not answer: {}; check its wiring (VCC 3.3 V, GND, SDA, SCL), AD0 "
      "(low: 0x68, high: 0x69) and `i2cdetect -y` on the bus; it is retried while the daemon runs",
      name, address, bus, why);
}

}  // namespace twinspin::hw
