// The error filter's readings for one step (MODEL.md §5, "Noisy readings inside F"; §11):
// what TwinEstimator gives the filter for a sample of its smoothing window, and the
// covariance analysis (tools/lib/covariance_analysis.h) for the simulator's noise-free
// samples, from one piece of code.
#pragma once

#include <cstddef>

#include "fusion/error_filter.h"
#include "fusion/reading_smoother.h"

namespace twinspin {

/// The filter's lag behind the newest sample, samples: the smoothing half window (s) at
/// the sample interval dt (s), rounded, at most what a window of kMaxSmoothingWindow
/// samples holds (2 lag + 2 samples).
[[nodiscard]] std::size_t smoothing_lag(double half_window, double dt);

/// The readings of one sample without smoothing, the accelerometers less their biases
/// (MODEL.md §11: f_kappa is the specific force, not the bias). No derivative of IMU B's
/// rate: where the attitude integrates these (the newest sample), the error filter's psi
/// states account for what the rate model at the smoothed readings removes beyond them.
[[nodiscard]] RateReadings raw_readings(const SyncedSample& s, const Vec3& accel_bias_a, const Vec3& accel_bias_b);

/// The filter step's input for window[center], the interval from window[center - 1]:
/// dt, the readings (raw in the data term; inside F with lag > 0 the fit of
/// smooth_gyro over window[center - lag .. center + lag] without the centre — gyros, the
/// accelerometers less their biases, IMU B's rate derivative — else the raw ones), the
/// gyro rows' validity and the encoders. The attitude and velocity fields are left at
/// their defaults for the caller. window[center + lag] must exist, and center > lag.
[[nodiscard]] FilterInput filter_readings(const SampleWindow& window, std::size_t center, std::size_t lag,
                                          const Vec3& accel_bias_a, const Vec3& accel_bias_b);

}  // namespace twinspin
