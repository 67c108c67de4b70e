// Encoder calibration (MODEL.md §9): with the vehicle still and a table turning at a
// constant rate, the gyro on the table's rotation axis integrates to the true angle up to
// a slow trend (gyro bias and its drift, Earth rate along the axis, scale error times the
// rate), while the encoder adds its systematic error dphi0(phi) (encoder_harmonics.h):
//
//   y(t) = e(t) - integral of the axis rate = c + trend(t) + dphi0(phi(t)) + noise,
//
// e the unwrapped reading. The trend is a Legendre series of degree D over the run, the
// error K harmonics of the angle (evaluated at the reading); their frequencies (k times
// the turn rate) lie far above the trend's, so one linear least-squares fit separates
// them. The normal equations are accumulated per sample (fixed size, no storage of the
// samples); solve() once at the end.
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "fusion/encoder_harmonics.h"

namespace twinspin {

struct EncoderCalibrationOptions {
  int harmonics = 4;             // K, 1..kMaxCalibrationHarmonics
  int trend_degree = 6;          // D, 0..kMaxTrendDegree
  double duration = 600.0;       // s: the run's length (the trend's time scale); later samples are refused
  double min_revolutions = 5.0;  // fewer: the fit is refused
};

inline constexpr int kMaxCalibrationHarmonics = 8;
inline constexpr int kMaxTrendDegree = 10;

struct EncoderCalibrationResult {
  bool ok = false;
  const char* reason = "";                 // why not ok
  std::vector<EncoderHarmonic> harmonics;  // k = 1..K
  double residual_rms = 0.0;               // rad, of y after the fit (noise + quantisation + what the model lacks)
  double revolutions = 0.0;
  std::size_t samples = 0;
};

class EncoderCalibrator {
 public:
  /// Throws std::invalid_argument for options out of range.
  explicit EncoderCalibrator(const EncoderCalibrationOptions& options = {});

  /// One sample: time t (s), the gyro rate about the table axis as the mean over the
  /// interval since the previous sample (rad/s; ignored for the first), the encoder
  /// reading at t (rad, raw, may wrap). Returns false (and ignores the sample) when t does
  /// not increase or lies beyond the run's duration.
  bool add(double t, double axis_rate_mean, double encoder);

  [[nodiscard]] EncoderCalibrationResult solve() const;

 private:
  static constexpr int kMaxCols = kMaxTrendDegree + 1 + 2 * kMaxCalibrationHarmonics;
  using Row = Eigen::Matrix<double, kMaxCols, 1>;

  EncoderCalibrationOptions options_;
  int cols_ = 0;
  Eigen::Matrix<double, kMaxCols, kMaxCols> AtA_ = Eigen::Matrix<double, kMaxCols, kMaxCols>::Zero();
  Row Aty_ = Row::Zero();
  double yty_ = 0.0;
  std::size_t n_ = 0;
  double t0_ = 0.0, t_prev_ = 0.0;
  double e_prev_ = 0.0, e_unwrapped_ = 0.0, e_start_ = 0.0;
  double integral_ = 0.0;  // rad, of the axis rate since t0
};

}  // namespace twinspin
