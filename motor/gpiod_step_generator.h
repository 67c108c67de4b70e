// Step pulses from a user-space thread on libgpiod 1.6 output lines (STEP, DIR, ENABLE):
// absolute clock_nanosleep(CLOCK_MONOTONIC) for every edge, so the schedule does not
// drift with the loop's own latency; SCHED_FIFO when the process may (CAP_SYS_NICE or
// LimitRTPRIO), a warning otherwise. Fine for a few kHz (hardware notes); the DIR set-up
// and the minimum pulse width come from StepTiming. Runs only on the rig (no
// /dev/gpiochip here) but is built everywhere.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "motor/step_generator.h"

namespace spdlog {
class logger;
}

namespace twinspin::motor {

struct GpiodStepLines {
  std::string chip = "gpiochip0";
  unsigned step = 0, dir = 0, enable = 0;
  bool enable_active_low = true;  // TB6600 ENA-: low enables the output stage
  bool dir_inverted = false;      // the motor turns the other way for DIR high
};

class GpiodStepGenerator final : public StepGenerator {
 public:
  /// Requests the lines (outputs, motor disabled) and starts the thread; throws
  /// std::runtime_error naming chip and line when it cannot.
  GpiodStepGenerator(const GpiodStepLines& lines, StepTiming timing, int rt_priority = 80,
                     std::shared_ptr<spdlog::logger> log = nullptr);
  ~GpiodStepGenerator() override;  // stops the thread and disables the motor
  GpiodStepGenerator(const GpiodStepGenerator&) = delete;
  GpiodStepGenerator& operator=(const GpiodStepGenerator&) = delete;

  void enable(bool on) override;
  void set_rate(double steps_per_s) override;
  [[nodiscard]] std::int64_t position() const override { return position_.load(std::memory_order_relaxed); }
  [[nodiscard]] bool enabled() const override { return enabled_.load(); }
  [[nodiscard]] double rate() const override { return rate_.load(); }
  /// Steps that came later than scheduled by more than one period (the thread was late).
  [[nodiscard]] std::uint64_t overruns() const { return overruns_.load(); }
  [[nodiscard]] bool realtime() const { return realtime_.load(); }

 private:
  struct Lines;
  void run();

  std::unique_ptr<Lines> lines_;
  StepTiming timing_;
  int rt_priority_;
  std::shared_ptr<spdlog::logger> log_;
  std::atomic<double> rate_{0.0};
  std::atomic<bool> enabled_{false};
  std::atomic<bool> stop_{false};
  std::atomic<bool> realtime_{false};
  std::atomic<std::int64_t> position_{0};
  std::atomic<std::uint64_t> overruns_{0};
  std::thread thread_;
};

}  // namespace twinspin::motor
