#include "fusion/filter_readings.h"

#include <algorithm>
#include <cmath>

namespace twinspin {

std::size_t smoothing_lag(double half_window, double dt) {
  constexpr std::size_t kMaxLag = (kMaxSmoothingWindow - 2) / 2;  // rounds down: 2 L + 2 samples must fit
  const auto max_lag = static_cast<double>(kMaxLag);
  return static_cast<std::size_t>(std::clamp(std::round(half_window / dt), 0.0, max_lag));
}

RateReadings raw_readings(const SyncedSample& s, const Vec3& accel_bias_a, const Vec3& accel_bias_b) {
  RateReadings j;
  j.gyro_a = j.gyro_a_f = s.gyro_a;
  j.gyro_b = j.gyro_b_f = s.gyro_b;
  // A missing IMU's accelerometers count as zero here (TwinEstimator::body_rate gives the
  // rate model the force of the IMU that is left in both frames).
  const bool a_ok = s.valid_a && s.acc_a.allFinite(), b_ok = s.valid_b && s.acc_b.allFinite();
  j.accel_a_f = a_ok ? Vec3(s.acc_a - accel_bias_a) : Vec3::Zero();
  j.accel_b_f = b_ok ? Vec3(s.acc_b - accel_bias_b) : Vec3::Zero();
  return j;
}

FilterInput filter_readings(const SampleWindow& window, std::size_t center, std::size_t lag, const Vec3& accel_bias_a,
                            const Vec3& accel_bias_b) {
  const SyncedSample& c = window[center];
  const SyncedSample& p = window[center - 1];
  FilterInput in;
  in.dt = c.t - p.t;
  in.gyro = raw_readings(c, accel_bias_a, accel_bias_b);
  in.gyro_valid = c.valid_a && c.valid_b;
  if (c.valid_a != c.valid_b) in.imu_left = c.valid_a ? FilterInput::ImuLeft::kA : FilterInput::ImuLeft::kB;
  if (lag > 0) {
    const SmoothedGyro sm = smooth_gyro(window, center - lag, center, center + lag);
    in.gyro.gyro_a_f = sm.gyro_a;
    in.gyro.gyro_b_f = sm.gyro_b;
    in.gyro.accel_a_f = sm.acc_a - accel_bias_a;
    in.gyro.accel_b_f = sm.acc_b - accel_bias_b;
    in.gyro.gyro_b_dot_f = sm.gyro_b_dot;
    in.gyro_valid = in.gyro_valid && sm.ok;
  }
  in.enc_a = c.enc_a;
  in.enc_b = c.enc_b;
  in.enc_a_valid = std::isfinite(c.enc_a);
  in.enc_b_valid = std::isfinite(c.enc_b);
  return in;
}

}  // namespace twinspin
