// The I²C bus as the MPU6050 driver sees it: register reads as one combined
// write-then-read transfer (repeated start, no stop between the register address and the
// data) and single-register writes. Implemented by the Linux i2c-dev bus
// (linux_i2c_bus.h) and by the register-level emulator (mpu6050_emulator.h).
//
// Errors are values, not exceptions: the driver retries them on its hot path, where
// nothing may allocate. describe_i2c_error() builds the message when one is logged.
#pragma once

#include <cstdint>
#include <span>
#include <string>

namespace twinspin::hw {

enum class I2cStatus {
  kOk,
  kNack,      // no acknowledge: device absent, wrong address, or busy (ENXIO/EREMOTEIO)
  kBusError,  // arbitration lost, timeout, stuck SDA/SCL (EAGAIN/ETIMEDOUT/EIO)
};

struct I2cResult {
  I2cStatus status = I2cStatus::kOk;
  int error_number = 0;  // errno of the failed ioctl, 0 for the emulator
  [[nodiscard]] bool ok() const { return status == I2cStatus::kOk; }
};

class I2cBus {
 public:
  virtual ~I2cBus() = default;
  /// Writes `reg` to the device at 7-bit `address`, then reads out.size() bytes.
  virtual I2cResult read_registers(std::uint8_t address, std::uint8_t reg, std::span<std::uint8_t> out) = 0;
  /// Writes one register.
  virtual I2cResult write_register(std::uint8_t address, std::uint8_t reg, std::uint8_t value) = 0;
  /// The bus's name for messages ("/dev/i2c-1", "emulated").
  [[nodiscard]] virtual const std::string& name() const = 0;
};

/// "/dev/i2c-1 address 0x68 register 0x74 (read 28 bytes): no acknowledge (errno 6: ...)".
std::string describe_i2c_error(const I2cBus& bus, std::uint8_t address, std::uint8_t reg, const char* what,
                               const I2cResult& r);

}  // namespace twinspin::hw
