// The table modulation law (MODEL.md §1): phi(t) = A sin(2 pi t / T) by default, or a
// constant rate, or stopped. Used by the motor controller to drive a table and by the
// simulator as the true table motion.
#pragma once

#include <numbers>

namespace twinspin::motor {

struct ModulationLaw {
  enum class Kind { kSine, kConstantRate, kStopped };
  Kind kind = Kind::kSine;
  double amplitude = std::numbers::pi / 2.0;  // rad (kSine)
  double period = 20.0;                       // s (kSine)
  double rate = 0.0;                          // rad/s (kConstantRate)
  double phase = 0.0;                         // rad, added to the sine argument

  /// Table angle at t, rad.
  [[nodiscard]] double angle(double t) const;
  /// Table rate at t, rad/s.
  [[nodiscard]] double rate_at(double t) const;
  /// Table acceleration at t, rad/s^2.
  [[nodiscard]] double accel_at(double t) const;
};

}  // namespace twinspin::motor
