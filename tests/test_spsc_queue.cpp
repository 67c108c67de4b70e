// The sensor -> fusion queue: order, drop-oldest accounting, try_push, and a concurrent
// producer and consumer that must see every item at most once and in order.
#include <atomic>
#include <cstdint>
#include <thread>

#include <gtest/gtest.h>

#include "daemon/spsc_queue.h"

using twinspin::daemon::SpscQueue;

TEST(SpscQueue, KeepsOrderAndDropsTheOldestWhenFull) {
  SpscQueue<int> q(4);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(q.push(i));
  EXPECT_EQ(q.size(), 4u);
  EXPECT_FALSE(q.push(4));  // drops 0
  EXPECT_FALSE(q.push(5));  // drops 1
  EXPECT_EQ(q.drops(), 2u);
  int v = -1;
  for (int expect = 2; expect <= 5; ++expect) {
    ASSERT_TRUE(q.pop(v));
    EXPECT_EQ(v, expect);
  }
  EXPECT_FALSE(q.pop(v));
}

TEST(SpscQueue, TryPushRefusesWhenFull) {
  SpscQueue<int> q(2);
  EXPECT_TRUE(q.try_push(1));
  EXPECT_TRUE(q.try_push(2));
  EXPECT_FALSE(q.try_push(3));
  EXPECT_EQ(q.drops(), 0u);
  int v = 0;
  ASSERT_TRUE(q.pop(v));
  EXPECT_EQ(v, 1);
}

TEST(SpscQueue, ConcurrentProducerNeverBlocksAndConsumerSeesIncreasingItems) {
  struct Item {
    std::uint64_t seq;
    std::uint64_t check;  // seq * 3: a torn copy would not match
  };
  SpscQueue<Item> q(64);
  constexpr std::uint64_t kN = 2'000'000;
  std::atomic<bool> done{false};
  std::uint64_t popped = 0, last = 0, bad = 0;
  bool first = true;
  std::thread consumer([&] {
    Item it{};
    for (;;) {
      if (q.pop(it)) {
        if (it.check != it.seq * 3 || (!first && it.seq <= last)) ++bad;
        first = false;
        last = it.seq;
        ++popped;
      } else if (done.load()) {
        if (!q.pop(it)) break;
        if (it.check != it.seq * 3 || it.seq <= last) ++bad;
        last = it.seq;
        ++popped;
      }
    }
  });
  for (std::uint64_t i = 1; i <= kN; ++i) q.push(Item{i, i * 3});
  done.store(true);
  consumer.join();
  EXPECT_EQ(bad, 0u);
  EXPECT_EQ(popped + q.drops(), kN);
  EXPECT_EQ(last, kN);  // the newest item is never dropped
}
