// Step pulses for a stepper driver (TB6600 / TMC2209 class: STEP, DIR, ENABLE inputs),
// commanded as a signed step rate. Implementations: a libgpiod thread
// (gpiod_step_generator.h) and the simulated table (simulated_table.h). A faster or
// jitter-free generator (PWM, DMA, a microcontroller) would sit behind the same interface.
#pragma once

#include <cstdint>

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
  /// Steps per second from now on; the sign is the direction. Clamped to the maximum rate.
  virtual void set_rate(double steps_per_s) = 0;
  /// Steps emitted so far, signed (forward +1, backward -1).
  [[nodiscard]] virtual std::int64_t position() const = 0;
  [[nodiscard]] virtual bool enabled() const = 0;
  [[nodiscard]] virtual double rate() const = 0;
};

}  // namespace twinspin::motor
