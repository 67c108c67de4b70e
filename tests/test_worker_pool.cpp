// common/worker_pool.h: every item of a run is visited exactly once; runs follow each other
// without losing or repeating work; the pool's threads really share a run; a worker that is
// held up does not hold the run up (the caller takes its items, from the back); a grid bank stepped through
// a pool is bit for bit the bank stepped on one thread, its scalar updates included.
#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "common/worker_pool.h"
#include "fusion/grid_bank.h"
#include "tests/support/simulated_inputs.h"

namespace twinspin {
namespace {

struct Visits {
  std::vector<std::atomic<int>> count;
  std::atomic<int> calls{0};
  explicit Visits(std::size_t n) : count(n) {}
  static void body(void* c, std::size_t begin, std::size_t end) {
    auto* v = static_cast<Visits*>(c);
    v->calls.fetch_add(1);
    for (std::size_t i = begin; i < end; ++i) v->count[i].fetch_add(1);
  }
};

TEST(WorkerPool, EveryItemOnceForAnyCountOfItemsAndThreads) {
  for (std::size_t threads : {1U, 2U, 3U, 5U}) {
    WorkerPool pool(threads);
    for (std::size_t n : {0U, 1U, 2U, 3U, 7U, 16U, 33U}) {
      // GIVEN a pool of `threads` and a loop of n items
      Visits v(n);
      // WHEN one run goes over them
      pool.run(n, &Visits::body, &v);
      // THEN each item was visited once, and no call was empty
      for (std::size_t i = 0; i < n; ++i)
        ASSERT_EQ(v.count[i].load(), 1) << threads << " threads, n " << n << ", item " << i;
      EXPECT_GE(v.calls.load(), n == 0 ? 0 : 1) << threads << " threads, n " << n;
      EXPECT_LE(v.calls.load(), static_cast<int>(n)) << threads << " threads, n " << n;
    }
  }
}

TEST(WorkerPool, ManyRunsBackToBackLoseNothingSpinningOrSleeping) {
  for (const auto spin : {std::chrono::microseconds(200), std::chrono::microseconds(0)}) {
    // GIVEN a pool whose workers spin for a while between runs, and one whose workers go to
    // sleep on the counter at once (every run wakes them)
    WorkerPool pool(3, spin);
    Visits v(10);
    // WHEN it runs 2000 times in a row
    for (int r = 0; r < 2000; ++r) pool.run(10, &Visits::body, &v);
    // THEN every item was done once per run
    for (std::size_t i = 0; i < 10; ++i)
      EXPECT_EQ(v.count[i].load(), 2000) << "spin " << spin.count() << " us, item " << i;
  }
}

TEST(WorkerPool, TheRangesRunOnDifferentThreads) {
  // GIVEN a pool of 2 and a body that records its thread and waits until both ranges have
  // started (which only two threads can do)
  WorkerPool pool(2);
  struct Meet {
    std::atomic<int> started{0};
    std::thread::id ids[2];
    static void body(void* c, std::size_t begin, std::size_t /*end*/) {
      auto* m = static_cast<Meet*>(c);
      m->ids[begin] = std::this_thread::get_id();
      m->started.fetch_add(1);
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
      while (m->started.load() < 2 && std::chrono::steady_clock::now() < deadline) std::this_thread::yield();
    }
  } meet;
  // WHEN it runs two items
  pool.run(2, &Meet::body, &meet);
  // THEN both ranges ran, at the same time, on two threads
  EXPECT_EQ(meet.started.load(), 2);
  EXPECT_NE(meet.ids[0], meet.ids[1]);
}

TEST(WorkerPool, AWorkerHeldUpInItsFirstItemDoesNotHoldUpTheRest) {
  // GIVEN a pool of 2 and a loop of 8 items whose body, on the worker thread, does not
  // return from its first item until the 7 others are done (a worker descheduled for the
  // rest of the run); the caller's part is items 0..3
  WorkerPool pool(2);
  struct Stall {
    std::thread::id caller = std::this_thread::get_id();
    std::atomic<int> done{0};
    std::atomic<bool> held{false};
    std::atomic<int> caller_items_of_second_part{0};
    std::vector<std::size_t> caller_order;  // the caller's items of the second part, in order (caller only)
    std::atomic<bool> timed_out{false};
    static void body(void* c, std::size_t begin, std::size_t end) {
      auto* s = static_cast<Stall*>(c);
      const bool on_caller = std::this_thread::get_id() == s->caller;
      if (!on_caller && !s->held.exchange(true)) {
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
        while (s->done.load() + static_cast<int>(end - begin) < 8) {
          if (std::chrono::steady_clock::now() > deadline) {
            s->timed_out = true;
            break;
          }
          std::this_thread::yield();
        }
      }
      if (on_caller) {
        for (std::size_t i = begin; i < end; ++i) {
          s->caller_items_of_second_part += i >= 4 ? 1 : 0;
          if (i >= 4) s->caller_order.push_back(i);
        }
      }
      s->done.fetch_add(static_cast<int>(end - begin));
    }
  } stall;
  // WHEN it runs them (the worker may also wake only after the caller took everything)
  pool.run(8, &Stall::body, &stall);
  // THEN all 8 were done, without waiting for the deadline, and the caller did items of
  // the worker's part: at least 3 if the worker was held in one of them, 4 if it came late
  EXPECT_EQ(stall.done.load(), 8);
  EXPECT_FALSE(stall.timed_out.load());
  EXPECT_GE(stall.caller_items_of_second_part.load(), 3);
  // AND it took them from the part's back, the last first (7, 6, 5, ...), leaving the
  // worker the front it had started on: the same items change threads run after run
  // when a thread is steadily behind
  for (std::size_t k = 0; k < stall.caller_order.size(); ++k) EXPECT_EQ(stall.caller_order[k], 7 - k) << k;
}

TEST(GridBankThreads, ABankSteppedThroughAPoolIsTheOneThreadBankBitForBit) {
  // GIVEN two banks of 16 filters with the same options, one stepped through a pool of 3
  const std::vector<FilterInput> inputs = testing::simulated_inputs(60.0, 7);
  ErrorFilterOptions fo;
  BankOptions bo;
  bo.size = 16;
  GridBank one(fo, bo), many(fo, bo);
  WorkerPool pool(3);
  many.set_runner(&pool);
  for (GridBank* b : {&one, &many}) {
    b->reset(inputs[0].enc_a, inputs[0].enc_b);
    b->start_attitude(Mat3::Identity() * 1e-6);
  }
  // WHEN both run the same inputs, with a stretch of missing gyro rows
  for (std::size_t k = 1; k < inputs.size(); ++k) {
    FilterInput in = inputs[k];
    in.gyro_valid = !(k > 3000 && k < 3100);
    const BankReport a = one.step(in);
    const BankReport b = many.step(in);
    if (k % 50 == 0) {
      // ... and scalar updates of the attitude states every 50 steps (the Earth-rate and
      // tilt updates' form), the third row far off so that the gate drops it
      std::array<FilterRow, 3> rows{};
      for (int i = 0; i < 3; ++i) rows[static_cast<std::size_t>(i)](state::kPsi + i) = 1.0;
      const std::array<double, 3> nu = {1e-4, -2e-4, 1.0};
      const std::size_t used_one = one.update_scalars(rows, nu, 1e-8, 10.8);
      ASSERT_EQ(used_one, many.update_scalars(rows, nu, 1e-8, 10.8)) << "step " << k;
      ASSERT_EQ(used_one, 2u) << "step " << k;
    }
    // THEN estimates, variances, weights and reports agree exactly, every step
    ASSERT_EQ(one.x(), many.x()) << "step " << k;
    ASSERT_EQ(one.variance(), many.variance()) << "step " << k;
    ASSERT_EQ(a.best.log_likelihood, b.best.log_likelihood) << "step " << k;
    ASSERT_EQ(a.best_index, b.best_index) << "step " << k;
    for (std::size_t j = 0; j < one.size(); ++j)
      ASSERT_EQ(one.weight(j), many.weight(j)) << "step " << k << ", filter " << j;
  }
  EXPECT_EQ(one.covariance(), many.covariance());
}

}  // namespace
}  // namespace twinspin
