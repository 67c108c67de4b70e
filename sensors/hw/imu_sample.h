// One IMU sample as the drivers deliver it: SI units in the sensor axes, stamped on the
// host's CLOCK_MONOTONIC. Gyro and accelerometer are means over (t - dt, t] — the
// convention of DATA-FORMATS.md (a sensor behind its low-pass filter delivers that).
#pragma once

#include <cstdint>

#include "fusion/frames.h"

namespace twinspin::hw {

struct ImuSample {
  double t = 0.0;              // s, host monotonic time of the sample instant
  double dt = 0.0;             // s, the sample interval it averages over (the chip's measured period)
  Vec3 gyro = Vec3::Zero();    // rad/s, sensor axes
  Vec3 acc = Vec3::Zero();     // m/s^2, sensor axes
  double temp_c = 0.0;         // degC
  std::uint64_t sequence = 0;  // counts samples since the driver started; jumps after lost samples
};

}  // namespace twinspin::hw
