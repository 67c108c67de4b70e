#include "sensors/hw/hardware_config.h"

namespace twinspin::hw {

HardwareConfig::HardwareConfig() {
  imu_a.driver.name = "imu_a";
  imu_a.driver.address = 0x68;
  imu_b.driver.name = "imu_b";
  imu_b.driver.address = 0x69;
  imu_a.int_line = 17;
  imu_b.int_line = 27;
  encoder_a.line_a = 5;
  encoder_a.line_b = 6;
  encoder_a.line_index = 13;
  encoder_b.line_a = 19;
  encoder_b.line_b = 26;
  encoder_b.line_index = 12;
  table_a.lines = {gpio_chip, 20, 21, 16, true, false};
  table_b.lines = {gpio_chip, 23, 24, 25, true, false};
  table_a.controller.name = "table_a";
  table_b.controller.name = "table_b";
}

}  // namespace twinspin::hw
