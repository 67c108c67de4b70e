#include "fusion/encoder_harmonics.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace twinspin {

double encoder_systematic_error(const std::vector<EncoderHarmonic>& harmonics, double phi) {
  return EncoderCorrection(harmonics).error(phi);
}

EncoderCorrection::EncoderCorrection(const std::vector<EncoderHarmonic>& harmonics) {
  if (harmonics.size() > kMaxEncoderHarmonics) {
    throw std::invalid_argument("encoder correction: at most " + std::to_string(kMaxEncoderHarmonics) +
                                " harmonics, got " + std::to_string(harmonics.size()));
  }
  for (const EncoderHarmonic& h : harmonics) {
    if (h.k < 1) throw std::invalid_argument("encoder correction: harmonic number k must be >= 1");
    h_[n_++] = h;
  }
}

bool harmonics_in_range(const std::vector<EncoderHarmonic>& harmonics, const char** why) {
  const char* reason = nullptr;
  double slope = 0.0;  // bound on |d dphi0 / d phi|
  for (const EncoderHarmonic& h : harmonics) {
    const double amplitude = std::hypot(h.a, h.b);
    if (!std::isfinite(h.a) || !std::isfinite(h.b)) {
      reason = "encoder harmonic coefficient not finite";
    } else if (h.k < 1 || h.k > kMaxEncoderHarmonicNumber) {
      reason = "encoder harmonic number k outside 1..64";
    } else if (amplitude > kMaxEncoderHarmonicAmplitude) {
      reason = "encoder harmonic amplitude beyond 2 deg";
    }
    if (reason != nullptr) break;
    slope += h.k * amplitude;
  }
  if (reason == nullptr && slope >= 1.0)
    reason = "encoder harmonics: the corrected angle would not increase with the reading";
  if (harmonics.size() > kMaxEncoderHarmonics) reason = "more than 16 encoder harmonics";
  if (why != nullptr) *why = reason != nullptr ? reason : "";
  return reason == nullptr;
}

double EncoderCorrection::error(double phi) const {
  double e = 0.0;
  for (std::size_t i = 0; i < n_; ++i) {
    const double kphi = h_[i].k * phi;
    e += h_[i].a * std::cos(kphi) + h_[i].b * std::sin(kphi);
  }
  return e;
}

std::vector<EncoderHarmonic> EncoderCorrection::harmonics() const { return {h_.begin(), h_.begin() + n_}; }

}  // namespace twinspin
