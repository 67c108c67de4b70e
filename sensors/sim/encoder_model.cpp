#include "sensors/sim/encoder_model.h"

#include <cmath>

namespace twinspin::sim {

double encoder_reading(double phi, const std::vector<EncoderHarmonic>& harmonics, double sigma, double n,
                       double resolution) {
  const double raw = phi + encoder_systematic_error(harmonics, phi) + sigma * n;
  if (resolution <= 0.0) return raw;
  return resolution * std::round(raw / resolution);
}

}  // namespace twinspin::sim
