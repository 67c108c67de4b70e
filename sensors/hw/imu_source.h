// What a sensor thread reads IMU samples from: the MPU6050 driver over I2C
// (mpu6050_driver.h) or the kernel's IIO driver (iio_imu.h).
#pragma once

#include <cstddef>
#include <optional>
#include <span>

#include "sensors/hw/imu_sample.h"

namespace twinspin::hw {

class ImuSource {
 public:
  virtual ~ImuSource() = default;
  /// Writes the new samples, oldest first, to out; returns how many. `data_ready`: the
  /// latest INT edge time where the source uses it (the IIO driver stamps by itself).
  virtual std::size_t read(std::optional<double> data_ready, std::span<ImuSample> out) = 0;
};

}  // namespace twinspin::hw
