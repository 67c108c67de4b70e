// Progress of one thread: the thread beats, the watchdog reads the age of the last beat.
#pragma once

#include <atomic>
#include <cstdint>

#include "daemon/backends.h"

namespace twinspin::daemon {

class Heartbeat {
 public:
  void beat() { last_ns_.store(monotonic_ns(), std::memory_order_relaxed); }
  /// Seconds since the last beat (large before the first).
  [[nodiscard]] double age_s() const {
    const std::int64_t last = last_ns_.load(std::memory_order_relaxed);
    return last == 0 ? 1e9 : static_cast<double>(monotonic_ns() - last) * 1e-9;
  }

 private:
  std::atomic<std::int64_t> last_ns_{0};
};

}  // namespace twinspin::daemon
