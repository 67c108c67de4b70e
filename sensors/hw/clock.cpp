#include "sensors/hw/clock.h"

#include <ctime>

namespace twinspin::hw {

double MonotonicClock::now() const {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace twinspin::hw
