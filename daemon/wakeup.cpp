#include "daemon/wakeup.h"

#include <cerrno>
#include <climits>
#include <ctime>

#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace twinspin::daemon {

namespace {

static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t), "a futex is a 32-bit word");

std::uint32_t* word(std::atomic<std::uint32_t>& a) {
  return reinterpret_cast<std::uint32_t*>(&a);  // NOLINT(cppcoreguidelines-pro-type-reinterpret-cast): futex word
}

}  // namespace

void Wakeup::release() {
  count_.fetch_add(1, std::memory_order_release);
  syscall(SYS_futex, word(count_), FUTEX_WAKE_PRIVATE, 1, nullptr, nullptr, 0);
}

bool Wakeup::wait_for(std::chrono::nanoseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const std::uint32_t c = count_.load(std::memory_order_acquire);
    if (c != seen_) {
      seen_ = c;
      return true;
    }
    const auto left = deadline - std::chrono::steady_clock::now();
    if (left <= std::chrono::nanoseconds::zero()) return false;
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(left).count();
    const timespec ts{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
    // Sleeps only while the word still holds c (EAGAIN otherwise); a release, the timeout
    // (ETIMEDOUT) or a signal (EINTR) ends the sleep, and the loop looks again.
    syscall(SYS_futex, word(count_), FUTEX_WAIT_PRIVATE, c, &ts, nullptr, 0);
  }
}

}  // namespace twinspin::daemon
