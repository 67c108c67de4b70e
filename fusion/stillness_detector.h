// Is the vehicle still? (MODEL.md §8: alignment and encoder calibration need it.) Over a
// sliding window of body-frame samples — the body rate and specific force the estimator
// computes, so the tables' own turning does not count as motion — the vehicle is still
// when the body rate stays within a few noise sigma of zero (Earth rate is far below
// them) and the specific force neither varies beyond its noise nor differs from gravity.
// Fixed-size window, no allocation.
#pragma once

#include <cstddef>

#include "fusion/frames.h"
#include "fusion/ring_buffer.h"
#include "fusion/units.h"

namespace twinspin {

struct StillnessOptions {
  double window = 2.0;  // s
  /// Noise densities of the body rate and specific force (Table 1: 0.033 deg/s and
  /// 0.056 m/s^2 per sample at 100 Hz); the per-sample sigma is density / sqrt(dt).
  double rate_density = 0.0033 * kDeg;  // rad/s/sqrt(Hz)
  double force_density = 0.0056;        // m/s^2/sqrt(Hz)
  /// Still while the window's RMS body rate and the specific force's per-axis standard
  /// deviation stay below margin times their noise sigma (motion adds power on top).
  double margin = 2.0;
  double gravity_tolerance = 0.2;  // m/s^2 on | |f| - g |
};

struct Stillness {
  bool still = false;
  bool window_full = false;
  double rate_rms = 0.0;       // rad/s, RMS of the body rate over the window
  double rate_sigma = 0.0;     // rad/s, per-sample sigma of a still body rate (noise, uncertainty)
  double force_std = 0.0;      // m/s^2, per-axis standard deviation of f (largest axis)
  double gravity_error = 0.0;  // m/s^2, |mean f| - g
};

class StillnessDetector {
 public:
  static constexpr std::size_t kMaxWindow = 2048;  // samples

  explicit StillnessDetector(const StillnessOptions& options = {}) : options_(options) {}

  /// One sample at interval dt (s): body rate (rad/s) and specific force (m/s^2), local
  /// gravity g (m/s^2). rate_uncertainty (rad/s) is what the body rate may carry beyond
  /// its white noise (a model error not yet estimated), added in quadrature to its
  /// sigma. Returns the verdict over the window ending here. A sample with a NaN or inf
  /// (or dt <= 0) is not still and empties the window.
  Stillness add(double dt, const Vec3& omega_ib_b, const Vec3& f_ib_b, double g, double rate_uncertainty = 0.0);
  void reset();

 private:
  struct Entry {
    Vec3 w, f;
  };
  StillnessOptions options_;
  RingBuffer<Entry, kMaxWindow> window_;
  Vec3 sum_w2_ = Vec3::Zero(), sum_f_ = Vec3::Zero(), sum_f2_ = Vec3::Zero();
};

}  // namespace twinspin
