// The encoder reading of MODEL.md §4: phi_m = phi + dphi0(phi) + dphi, with the systematic
// error dphi0 a sum of harmonics of the true angle, white noise dphi and quantisation.
#pragma once

#include <numbers>
#include <vector>

#include "fusion/encoder_harmonics.h"

namespace twinspin::sim {

using twinspin::encoder_systematic_error;
using twinspin::EncoderHarmonic;

/// The reading from the true angle phi (rad) and one standard normal n:
/// quantise(phi + dphi0(phi) + sigma n). quantise rounds to the nearest multiple of
/// `resolution` (rad; <= 0: no quantisation), i.e. the reading is a whole count times the
/// resolution and the quantisation error is uniform on +-resolution/2 (unbiased).
[[nodiscard]] double encoder_reading(double phi, const std::vector<EncoderHarmonic>& harmonics, double sigma, double n,
                                     double resolution);

/// 10 000 counts per revolution (0.036 deg).
inline constexpr double kEncoderResolution = 2.0 * std::numbers::pi / 10000.0;

}  // namespace twinspin::sim
