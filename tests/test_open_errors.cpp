// The rig's device errors name the device and what is missing (sensors/hw/open_errors.h).
#include <cerrno>
#include <stdexcept>
#include <system_error>

#include <gtest/gtest.h>

#include "sensors/hw/open_errors.h"

using twinspin::hw::explain_absent_imu;
using twinspin::hw::explain_open_failure;

namespace {
bool has(const std::string& text, const char* part) { return text.find(part) != std::string::npos; }
}  // namespace

TEST(OpenErrors, APermissionErrorNamesTheDeviceTheGroupAndTheUnitSetting) {
  const std::string i2c =
      explain_open_failure(std::system_error(EACCES, std::generic_category(), "cannot open I2C bus /dev/i2c-1"));
  EXPECT_TRUE(has(i2c, "/dev/i2c-1")) << i2c;
  EXPECT_TRUE(has(i2c, "the group i2c")) << i2c;
  EXPECT_TRUE(has(i2c, "DeviceAllow=char-i2c")) << i2c;
  const std::string gpio =
      explain_open_failure(std::runtime_error("gpio chip 'gpiochip0': cannot open: Permission denied"));
  EXPECT_TRUE(has(gpio, "gpiochip0")) << gpio;
  EXPECT_TRUE(has(gpio, "the group gpio")) << gpio;
  EXPECT_TRUE(has(gpio, "DeviceAllow=char-gpiochip")) << gpio;
}

TEST(OpenErrors, AMissingDeviceOrABusyLineSaysWhatToCheck) {
  const std::string bus =
      explain_open_failure(std::system_error(ENOENT, std::generic_category(), "cannot open I2C bus /dev/i2c-7"));
  EXPECT_TRUE(has(bus, "/dev/i2c-7")) << bus;
  EXPECT_TRUE(has(bus, "i2c-dev")) << bus;
  const std::string chip =
      explain_open_failure(std::runtime_error("gpio chip 'gpiochip9': cannot open: No such file or directory"));
  EXPECT_TRUE(has(chip, "gpio_chip in hardware.yaml")) << chip;
  const std::string busy = explain_open_failure(
      std::runtime_error("gpio gpiochip0 line 5: cannot request both edges: Device or resource busy"));
  EXPECT_TRUE(has(busy, "line 5")) << busy;
  EXPECT_TRUE(has(busy, "another program")) << busy;
  // Anything else is passed on as it is
  EXPECT_EQ(explain_open_failure(std::runtime_error("epoll_create1: out of memory")), "epoll_create1: out of memory");
}

TEST(OpenErrors, AnImuThatDoesNotAnswerNamesBusAddressAndWiring) {
  const std::string m = explain_absent_imu("imu_b", "/dev/i2c-1", 0x69, "no acknowledge");
  EXPECT_TRUE(has(m, "imu_b (address 0x69 on /dev/i2c-1)")) << m;
  EXPECT_TRUE(has(m, "AD0")) << m;
  EXPECT_TRUE(has(m, "i2cdetect")) << m;
}
