// The sensor -> fusion queue: order, drop-oldest accounting, try_push, and a concurrent
// producer and consumer that must see every item at most once and in order. The
// concurrent tests are the ones ThreadSanitizer runs (tools/sanitize.sh tsan): a slot the
// producer writes while the consumer copies it is a data race even when the copy is thrown
// away.
#include <array>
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

TEST(SpscQueue, AFullQueueOfLargeItemsOverwrittenWhileTheConsumerCopiesGivesNoTornItem) {
  // Two slots and items of 1 KiB: the producer drops (and rewrites) the item the consumer
  // is copying most of the time.
  struct Item {
    std::array<std::uint64_t, 128> words{};
  };
  SpscQueue<Item> q(2);
  constexpr std::uint64_t kN = 200'000;
  std::atomic<bool> done{false};
  std::uint64_t popped = 0, last = 0, torn = 0, reordered = 0;
  auto check = [&](const Item& it) {
    for (std::uint64_t w : it.words)
      if (w != it.words[0]) ++torn;
    if (popped > 0 && it.words[0] <= last) ++reordered;
    last = it.words[0];
    ++popped;
  };
  std::thread consumer([&] {
    Item it;
    for (;;) {
      if (q.pop(it)) {
        check(it);
      } else if (done.load()) {
        while (q.pop(it)) check(it);
        break;
      }
    }
  });
  Item item;
  for (std::uint64_t i = 1; i <= kN; ++i) {
    item.words.fill(i);
    q.push(item);
  }
  done.store(true);
  consumer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(reordered, 0u);
  EXPECT_EQ(popped + q.drops(), kN);
  EXPECT_GT(q.drops(), 0u);  // the producer did overwrite: the case under test happened
  EXPECT_EQ(last, kN);
}
