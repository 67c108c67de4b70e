// Paces samples against CLOCK_MONOTONIC: sample time t is due at start + t / time_scale.
// time_scale 0 is the virtual clock: nothing waits.
#pragma once

#include <cstdint>

namespace twinspin::daemon {

class Pacer {
 public:
  explicit Pacer(double time_scale) : scale_(time_scale) {}
  /// Waits until sample time t is due; returns the CLOCK_MONOTONIC time stamp of the sample, ns.
  std::int64_t wait_for(double t);
  [[nodiscard]] bool virtual_clock() const { return scale_ == 0.0; }

 private:
  double scale_;
  bool started_ = false;
  std::int64_t origin_ns_ = 0;  // monotonic ns of sample time 0
};

}  // namespace twinspin::daemon
