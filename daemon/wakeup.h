// Wakes the fusion thread when the sensor thread has pushed a sample: an event counter
// on a Linux futex. release() never blocks (an atomic increment and one FUTEX_WAKE);
// wait_for() sleeps in the kernel until a release or the timeout, with no spinning.
//
// Why not std::counting_semaphore: libstdc++ 12's timed acquire spins with sched_yield()
// before it sleeps. On a machine with many runnable tasks each yield waits a whole round
// of the run queue; the fusion thread was measured missing its 2 s heartbeat several
// times a minute at a load of ~15 on 2 cores, while needing 2 % of a core.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>

namespace twinspin::daemon {

class Wakeup {
 public:
  /// Producer (any thread): counts an event and wakes the waiter.
  void release();
  /// Consumer (one thread): true at once when release() was called since the last true
  /// return, else sleeps until it is or `timeout` has passed (false).
  bool wait_for(std::chrono::nanoseconds timeout);

 private:
  std::atomic<std::uint32_t> count_{0};
  std::uint32_t seen_ = 0;  // the consumer's: count_ at its last true return
};

}  // namespace twinspin::daemon
