// Time sources for the hardware code. Everything in sensors/hw and motor/ takes its time
// from a Clock so that the same code runs on CLOCK_MONOTONIC (the kernel's GPIO event
// stamps use it too) and on the virtual clock the emulators advance in tests.
#pragma once

namespace twinspin::hw {

class Clock {
 public:
  virtual ~Clock() = default;
  /// Seconds on this clock's time base.
  [[nodiscard]] virtual double now() const = 0;
};

/// CLOCK_MONOTONIC in seconds (the time base of libgpiod 1.6 edge events since Linux 5.7).
class MonotonicClock final : public Clock {
 public:
  [[nodiscard]] double now() const override;
};

/// A clock that moves only when told to (tests, emulators, --emulate).
class VirtualClock final : public Clock {
 public:
  explicit VirtualClock(double t0 = 0.0) : t_(t0) {}
  [[nodiscard]] double now() const override { return t_; }
  void set(double t) { t_ = t > t_ ? t : t_; }  // never backwards
  void advance(double dt) { t_ += dt > 0.0 ? dt : 0.0; }

 private:
  double t_;
};

}  // namespace twinspin::hw
