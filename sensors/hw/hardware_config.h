// Everything the hardware needs to know of the rig (config/hardware.yaml, loaded by
// config/hardware_config.h): the I2C bus and both IMUs, the GPIO lines of the encoders
// and the stepper drivers, the tables' limits (their law: config/table_law.h). Defaults are the reference
// rig's; every value is SI inside (the YAML keys carry the units they are written in).
#pragma once

#include <string>

#include "motor/gpiod_step_generator.h"
#include "motor/table_controller.h"
#include "sensors/hw/axis_remap.h"
#include "sensors/hw/mpu6050_driver.h"
#include "sensors/hw/quadrature_decoder.h"

namespace twinspin::hw {

struct ImuConfig {
  Mpu6050Options driver;
  int int_line = -1;   // GPIO line of the INT (data-ready) output; -1: not wired, stamps from read times
  AxisRemap mounting;  // chip axes → the model's sensor axes
};

struct EncoderConfig {
  QuadratureOptions decoder;
  unsigned line_a = 0, line_b = 0, line_index = 0;  // GPIO lines
};

struct TableConfig {
  motor::GpiodStepLines lines;
  motor::StepTiming timing;
  motor::TableControllerOptions controller;
};

struct HardwareConfig {
  std::string i2c_bus = "/dev/i2c-1";
  std::string gpio_chip = "gpiochip0";
  int step_rt_priority = 80;  // SCHED_FIFO priority of the step threads
  ImuConfig imu_a, imu_b;
  EncoderConfig encoder_a, encoder_b;
  TableConfig table_a, table_b;

  HardwareConfig();  // the reference rig's wiring
};

}  // namespace twinspin::hw
