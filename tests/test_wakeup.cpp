// daemon/wakeup.h: the fusion thread's wake-up from the sensor thread.
#include <atomic>
#include <chrono>
#include <thread>

#include <gtest/gtest.h>

#include "daemon/wakeup.h"

using namespace std::chrono_literals;
using twinspin::daemon::Wakeup;

TEST(Wakeup, TimesOutWithoutAReleaseAndReturnsAtOnceAfterOne) {
  Wakeup w;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(w.wait_for(30ms));
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 30ms);  // it waited (a lower bound only)
  w.release();
  w.release();
  EXPECT_TRUE(w.wait_for(0ns));  // releases since the last wait count as one wake-up
  EXPECT_FALSE(w.wait_for(0ns));
}

TEST(Wakeup, AReleaseFromAnotherThreadEndsTheWaitAndNoneIsLost) {
  Wakeup w;
  std::atomic<int> produced{0};
  constexpr int kItems = 20000;
  std::thread producer([&] {
    for (int i = 0; i < kItems; ++i) {
      produced.fetch_add(1, std::memory_order_release);
      w.release();
    }
  });
  // The consumer's pattern: wait, then take everything produced so far. Every item is
  // seen, and a wait never sleeps past a release (the 60 s timeout would show).
  int consumed = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (consumed < kItems) {
    if (produced.load(std::memory_order_acquire) == consumed) {
      ASSERT_TRUE(w.wait_for(60s)) << consumed;
    }
    consumed = produced.load(std::memory_order_acquire);
  }
  producer.join();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 60s);
  EXPECT_EQ(consumed, kItems);
}
