#include "sensors/sim/sensor_errors.h"

namespace twinspin::sim {

ImuErrors draw_imu_errors(NormalStream& rng, const ImuErrorSigmas& s) {
  ImuErrors e;
  e.gyro_bias0 = s.gyro_bias * rng.normal3();
  Misalignment& m = e.misalignment;
  for (double* angle : {&m.x_y, &m.x_z, &m.y_x, &m.y_z, &m.z_x, &m.z_y}) *angle = s.misalignment * rng.normal();
  e.scale = s.scale * rng.normal3();
  e.accel_bias = s.accel_bias * rng.normal3();
  return e;
}

}  // namespace twinspin::sim
