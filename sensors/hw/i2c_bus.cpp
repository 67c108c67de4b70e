#include "sensors/hw/i2c_bus.h"

#include <cstring>

#include <fmt/format.h>

namespace twinspin::hw {

std::string describe_i2c_error(const I2cBus& bus, std::uint8_t address, std::uint8_t reg, const char* what,
                               const I2cResult& r) {
  const char* kind = r.status == I2cStatus::kNack ? "no acknowledge" : "bus error";
  std::string msg = fmt::format("{} address 0x{:02x} register 0x{:02x} ({}): {}", bus.name(), address, reg, what, kind);
  if (r.error_number != 0) msg += fmt::format(" (errno {}: {})", r.error_number, std::strerror(r.error_number));
  return msg;
}

}  // namespace twinspin::hw
