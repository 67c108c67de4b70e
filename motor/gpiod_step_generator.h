// Step pulses from a user-space thread on libgpiod 1.6 output lines (STEP, DIR, ENABLE):
// absolute clock_nanosleep(CLOCK_MONOTONIC) for every edge, so the schedule does not
// drift with the loop's own latency; SCHED_FIFO when the process may (CAP_SYS_NICE or
// LimitRTPRIO), a warning otherwise. Fine for a few kHz (hardware notes); the DIR set-up
// and the minimum pulse width come from StepTiming. Runs only on the rig (no
// /dev/gpiochip here) but is built everywhere; tests drive the same thread through
// StepOutputs of their own.
//
// A line that fails (the GPIO chip vanished: libgpiod throws) ends the thread: the steps
// stop, the motor is freed if the ENABLE line still answers, and fault() says why; the
// controller stops the table on it (table_controller.h).
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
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

/// The three output lines' physical levels; each call may throw (std::system_error from
/// libgpiod when the chip is gone).
class StepOutputs {
 public:
  virtual ~StepOutputs() = default;
  virtual void step(int level) = 0;
  virtual void dir(int level) = 0;
  virtual void enable(int level) = 0;
};

class GpiodStepGenerator final : public StepGenerator {
 public:
  /// Requests the lines (outputs, motor disabled) and starts the thread; throws
  /// std::runtime_error naming chip and line when it cannot.
  GpiodStepGenerator(const GpiodStepLines& lines, StepTiming timing, int rt_priority = 80,
                     std::shared_ptr<spdlog::logger> log = nullptr);
  /// The same thread on other outputs (tests); `lines` gives the polarities.
  GpiodStepGenerator(std::unique_ptr<StepOutputs> outputs, const GpiodStepLines& lines, StepTiming timing,
                     int rt_priority = 80, std::shared_ptr<spdlog::logger> log = nullptr);
  ~GpiodStepGenerator() override;  // stops the thread and disables the motor
  GpiodStepGenerator(const GpiodStepGenerator&) = delete;
  GpiodStepGenerator& operator=(const GpiodStepGenerator&) = delete;

  /// Throws what the ENABLE line throws; does nothing once the generator failed.
  void enable(bool on) override;
  void set_rate(double steps_per_s) override;
  [[nodiscard]] std::int64_t position() const override { return position_.load(std::memory_order_relaxed); }
  [[nodiscard]] bool enabled() const override { return enabled_.load(); }
  [[nodiscard]] double rate() const override { return rate_.load(); }
  [[nodiscard]] std::string fault() const override;
  /// Steps that came later than scheduled by more than one period (the thread was late).
  [[nodiscard]] std::uint64_t overruns() const { return overruns_.load(); }
  [[nodiscard]] bool realtime() const { return realtime_.load(); }

 private:
  void run();
  void steps();
  void fail(const std::string& why);
  [[nodiscard]] int enable_level(bool on) const { return on == !lines_.enable_active_low ? 1 : 0; }

  std::unique_ptr<StepOutputs> out_;
  GpiodStepLines lines_;
  StepTiming timing_;
  int rt_priority_;
  std::shared_ptr<spdlog::logger> log_;
  std::atomic<double> rate_{0.0};
  std::atomic<bool> enabled_{false};
  std::atomic<bool> stop_{false};
  std::atomic<bool> realtime_{false};
  std::atomic<bool> failed_{false};
  std::atomic<std::int64_t> position_{0};
  std::atomic<std::uint64_t> overruns_{0};
  mutable std::mutex fault_mutex_;
  std::string fault_;  // under fault_mutex_
  std::thread thread_;
};

}  // namespace twinspin::motor
