#include "daemon/pacer.h"

#include <cerrno>
#include <ctime>

#include "daemon/backends.h"

namespace twinspin::daemon {

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::int64_t realtime_offset_ns() {
  timespec real{}, mono{};
  clock_gettime(CLOCK_REALTIME, &real);
  clock_gettime(CLOCK_MONOTONIC, &mono);
  return static_cast<std::int64_t>(real.tv_sec - mono.tv_sec) * 1'000'000'000 + (real.tv_nsec - mono.tv_nsec);
}

std::int64_t Pacer::wait_for(double t) {
  const std::int64_t now = monotonic_ns();
  if (scale_ == 0.0) return now;
  const auto offset = static_cast<std::int64_t>(t / scale_ * 1e9);
  if (!started_) {
    origin_ns_ = now - offset;
    started_ = true;
    return now;
  }
  const std::int64_t due = origin_ns_ + offset;
  if (due <= now) return now;  // late: no catching up by sleeping less later
  timespec ts{static_cast<time_t>(due / 1'000'000'000), static_cast<long>(due % 1'000'000'000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
  return due;
}

}  // namespace twinspin::daemon
