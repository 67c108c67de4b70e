// Smoothed IMU readings for the rows of F (MODEL.md §5, "Noisy readings inside F").
//
// F is built from the measured rates, whose noise is the noise of the data term
// (errors in variables). The rows therefore use, for sample c, a local quadratic
// least-squares fit over the samples within +-half_window of c that EXCLUDES sample c
// itself, evaluated at c. The fit uses the samples' interval midpoints as abscissae, so
// jittered or missing (invalid) samples are handled; it needs half_window of look-ahead,
// which is why the error filter runs that much behind the newest sample.
#pragma once

#include "fusion/frames.h"
#include "fusion/ring_buffer.h"
#include "fusion/synced_sample.h"

namespace twinspin {

inline constexpr std::size_t kMaxSmoothingWindow = 1024;  // samples (±0.5 s at 1 kHz)
using SampleWindow = RingBuffer<SyncedSample, kMaxSmoothingWindow>;

struct SmoothedGyro {
  Vec3 gyro_a = Vec3::Zero();  // rad/s
  Vec3 gyro_b = Vec3::Zero();
  Vec3 acc_a = Vec3::Zero();  // m/s^2: the specific force of MODEL.md §11's G_kappa f_kappa
  Vec3 acc_b = Vec3::Zero();
  Vec3 gyro_b_dot = Vec3::Zero();  // rad/s^2: d(J_B)/dt for IMU B's time offset (MODEL.md §11)
  bool ok = false;                 // false when too few valid neighbours (fewer than 4 per side-total)
};

/// Quadratic fit of both IMUs' gyros and accelerometers over window[first..last] without
/// window[center], at the interval midpoint of window[center] (and the slope of IMU B's
/// gyro fit there). Samples with valid_a / valid_b false are left out of that IMU's fit.
/// window[first - 1] must exist when first > 0 (for its interval).
SmoothedGyro smooth_gyro(const SampleWindow& window, std::size_t first, std::size_t center, std::size_t last);

/// Encoder angles [enc_a, enc_b] (rad) at times t_now and t_prev from a quadratic fit
/// over window[first..last] (point samples at their time stamps; the encoders' noise
/// and quantisation averaged). Used for the table angles while a gyro row is missing.
struct EncoderFit {
  Eigen::Vector2d now = Eigen::Vector2d::Zero();
  Eigen::Vector2d prev = Eigen::Vector2d::Zero();
  bool ok = false;
};
EncoderFit fit_encoders(const SampleWindow& window, std::size_t first, std::size_t last, double t_now, double t_prev);

}  // namespace twinspin
