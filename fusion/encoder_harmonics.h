// The systematic encoder error of MODEL.md §4 and §9: dphi0(phi) = sum_k (a_k cos k phi +
// b_k sin k phi), a few harmonics of the true table angle. The simulator adds it to the
// true angle; a calibration (encoder_calibration.h) estimates it and EncoderCorrection
// removes it from every reading.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

namespace twinspin {

/// One harmonic of the systematic encoder error: a cos(k phi) + b sin(k phi).
struct EncoderHarmonic {
  int k = 1;       // harmonic number, >= 1
  double a = 0.0;  // rad, cosine coefficient
  double b = 0.0;  // rad, sine coefficient
};

/// dphi0(phi) = sum_k (a_k cos k phi + b_k sin k phi), rad.
[[nodiscard]] double encoder_systematic_error(const std::vector<EncoderHarmonic>& harmonics, double phi);

/// Most harmonics a correction table holds.
inline constexpr std::size_t kMaxEncoderHarmonics = 16;

/// Largest harmonic number and amplitude sqrt(a^2 + b^2) a usable correction table has
/// (MODEL.md §9 fits a few harmonics of a few tenths of a degree).
inline constexpr int kMaxEncoderHarmonicNumber = 64;
inline constexpr double kMaxEncoderHarmonicAmplitude = 0.035;  // rad, 2 deg

/// Whether a table from a file can correct readings: finite coefficients, 1 <= k <=
/// kMaxEncoderHarmonicNumber, amplitudes at most kMaxEncoderHarmonicAmplitude, and
/// sum k amplitude_k < 1 (reading - dphi0(reading) then still increases with the reading).
/// `why` says what is wrong ("" when usable).
[[nodiscard]] bool harmonics_in_range(const std::vector<EncoderHarmonic>& harmonics, const char** why);

/// A calibrated encoder's correction table: reading - dphi0(reading). Evaluating dphi0 at
/// the reading instead of the true angle leaves an error of dphi0' dphi0 (below 0.002 deg
/// for +-0.3 deg in the first four harmonics). Fixed size: applied to every sample.
class EncoderCorrection {
 public:
  EncoderCorrection() = default;
  /// Throws std::invalid_argument for more than kMaxEncoderHarmonics or k < 1.
  explicit EncoderCorrection(const std::vector<EncoderHarmonic>& harmonics);

  [[nodiscard]] double error(double phi) const;  // dphi0(phi), rad
  [[nodiscard]] double correct(double reading) const { return n_ == 0 ? reading : reading - error(reading); }
  [[nodiscard]] std::size_t size() const { return n_; }
  [[nodiscard]] std::vector<EncoderHarmonic> harmonics() const;

 private:
  std::array<EncoderHarmonic, kMaxEncoderHarmonics> h_{};
  std::size_t n_ = 0;
};

}  // namespace twinspin
