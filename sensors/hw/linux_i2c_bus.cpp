#include "sensors/hw/linux_i2c_bus.h"

#include <array>
#include <cerrno>
#include <system_error>

#include <fcntl.h>
#include <linux/i2c-dev.h>
#include <linux/i2c.h>
#include <sys/ioctl.h>
#include <unistd.h>

namespace twinspin::hw {

namespace {

I2cResult result_of_errno(int e) {
  // i2c-dev reports a missing acknowledge as ENXIO (most adapters) or EREMOTEIO.
  if (e == ENXIO || e == EREMOTEIO) return {I2cStatus::kNack, e};
  return {I2cStatus::kBusError, e};
}

I2cResult transfer(int fd, std::span<i2c_msg> msgs) {
  i2c_rdwr_ioctl_data data{};
  data.msgs = msgs.data();
  data.nmsgs = static_cast<__u32>(msgs.size());
  for (;;) {
    if (ioctl(fd, I2C_RDWR, &data) >= 0) return {};
    if (errno != EINTR) return result_of_errno(errno);
  }
}

}  // namespace

LinuxI2cBus::LinuxI2cBus(std::string device_path)
    : path_(std::move(device_path)), fd_(::open(path_.c_str(), O_RDWR | O_CLOEXEC)) {
  if (fd_ < 0) throw std::system_error(errno, std::generic_category(), "cannot open I2C bus " + path_);
  unsigned long funcs = 0;
  if (ioctl(fd_, I2C_FUNCS, &funcs) < 0 || (funcs & I2C_FUNC_I2C) == 0) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    throw std::system_error(e != 0 ? e : ENOTSUP, std::generic_category(),
                            path_ + ": adapter does not do plain I2C transfers (I2C_FUNC_I2C, needed for I2C_RDWR)");
  }
}

LinuxI2cBus::~LinuxI2cBus() {
  if (fd_ >= 0) ::close(fd_);
}

I2cResult LinuxI2cBus::read_registers(std::uint8_t address, std::uint8_t reg, std::span<std::uint8_t> out) {
  std::uint8_t reg_byte = reg;
  std::array<i2c_msg, 2> msgs{};
  msgs[0].addr = address;
  msgs[0].flags = 0;
  msgs[0].len = 1;
  msgs[0].buf = &reg_byte;
  msgs[1].addr = address;
  msgs[1].flags = I2C_M_RD;
  msgs[1].len = static_cast<__u16>(out.size());
  msgs[1].buf = out.data();
  return transfer(fd_, msgs);
}

I2cResult LinuxI2cBus::write_register(std::uint8_t address, std::uint8_t reg, std::uint8_t value) {
  std::array<std::uint8_t, 2> bytes{reg, value};
  std::array<i2c_msg, 1> msgs{};
  msgs[0].addr = address;
  msgs[0].flags = 0;
  msgs[0].len = 2;
  msgs[0].buf = bytes.data();
  return transfer(fd_, msgs);
}

}  // namespace twinspin::hw
