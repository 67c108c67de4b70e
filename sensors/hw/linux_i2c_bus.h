// The Linux i2c-dev bus: /dev/i2c-N, one ioctl(I2C_RDWR) per combined transfer
// (linux/i2c-dev.h, linux/i2c.h). Cannot run on the build machine (no /dev/i2c-*) but is
// built everywhere.
#pragma once

#include <string>

#include "sensors/hw/i2c_bus.h"

namespace twinspin::hw {

class LinuxI2cBus final : public I2cBus {
 public:
  /// Opens the bus; throws std::system_error naming the path when it cannot.
  explicit LinuxI2cBus(std::string device_path);
  ~LinuxI2cBus() override;
  LinuxI2cBus(const LinuxI2cBus&) = delete;
  LinuxI2cBus& operator=(const LinuxI2cBus&) = delete;

  I2cResult read_registers(std::uint8_t address, std::uint8_t reg, std::span<std::uint8_t> out) override;
  I2cResult write_register(std::uint8_t address, std::uint8_t reg, std::uint8_t value) override;
  [[nodiscard]] const std::string& name() const override { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

}  // namespace twinspin::hw
