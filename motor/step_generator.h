// Step pulses for a stepper driver (TB6600 / TMC2209 class: STEP, DIR, ENABLE inputs),
// commanded as a signed step rate. Implementations: a libgpiod thread
// (gpiod_step_generator.h) and the simulated table (simulated_table.h). A faster or
// jitter-free generator (PWM, DMA, a microcontroller) would sit behind the same interface.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

namespace twinspin::motor {

struct StepTiming {
  double min_pulse_s = 7.5e-6;      // STEP high time (TB6600: >= 5-7.5 us, TMC2209: >= 100 ns)
  double dir_setup_s = 5e-6;        // DIR stable before the STEP edge
  double enable_settle_s = 5e-3;    // after ENABLE, before the first step
  double max_rate_steps_s = 20000;  // the generator's limit
};

class StepGenerator {
 public:
  virtual ~StepGenerator() = default;
  /// Energises (true) or frees (false) the motor; a disabled generator emits no steps.
  virtual void enable(bool on) = 0;
  /// Steps per second from now on; the sign is the direction. Clamped to the maximum rate;
  /// a rate that is not finite stops the steps (sanitized_rate()).
  virtual void set_rate(double steps_per_s) = 0;
  /// Steps emitted so far, signed (forward +1, backward -1).
  [[nodiscard]] virtual std::int64_t position() const = 0;
  [[nodiscard]] virtual bool enabled() const = 0;
  [[nodiscard]] virtual double rate() const = 0;
  /// Why the generator stopped on its own (its lines failed: a GPIO chip that vanished);
  /// "" while it works. A generator that failed emits no more steps.
  [[nodiscard]] virtual std::string fault() const { return {}; }
};

/// A commanded rate the step timing can use: NaN and +-inf give 0 (no steps), the rest is
/// clamped to +-max_rate_steps_s.
[[nodiscard]] inline double sanitized_rate(double steps_per_s, double max_rate_steps_s) {
  return std::isfinite(steps_per_s) ? std::clamp(steps_per_s, -max_rate_steps_s, max_rate_steps_s) : 0.0;
}

/// Longest step period the timing uses, ns (1000 s): a slower rate waits this long, so no
/// rate, however tiny, gives a period beyond the range of the nanosecond clock.
inline constexpr std::int64_t kMaxStepPeriodNs = 1000LL * 1000000000LL;

/// The period of a step at `steps_per_s` (finite, non-zero), ns, at most kMaxStepPeriodNs.
[[nodiscard]] inline std::int64_t step_period_ns(double steps_per_s) {
  const double period = 1e9 / std::abs(steps_per_s);  // +inf for a denormal rate
  return period < static_cast<double>(kMaxStepPeriodNs) ? static_cast<std::int64_t>(period) : kMaxStepPeriodNs;
}

}  // namespace twinspin::motor
