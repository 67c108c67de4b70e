#include "motor/modulation_law.h"

#include <cmath>

namespace twinspin::motor {

namespace {
double omega_of(const ModulationLaw& law) { return 2.0 * std::numbers::pi / law.period; }
}  // namespace

double ModulationLaw::angle(double t) const {
  switch (kind) {
    case Kind::kSine: return amplitude * std::sin(omega_of(*this) * t + phase);
    case Kind::kConstantRate: return rate * t;
    case Kind::kStopped: return 0.0;
  }
  return 0.0;
}

double ModulationLaw::rate_at(double t) const {
  switch (kind) {
    case Kind::kSine: return amplitude * omega_of(*this) * std::cos(omega_of(*this) * t + phase);
    case Kind::kConstantRate: return rate;
    case Kind::kStopped: return 0.0;
  }
  return 0.0;
}

double ModulationLaw::accel_at(double t) const {
  switch (kind) {
    case Kind::kSine: {
      const double w = omega_of(*this);
      return -amplitude * w * w * std::sin(w * t + phase);
    }
    case Kind::kConstantRate:
    case Kind::kStopped: return 0.0;
  }
  return 0.0;
}

}  // namespace twinspin::motor
