// How a loop over independent items may run on several threads without fusion/ owning one.
// fusion/ is pure math: the caller that has threads (the daemon's fusion thread, the replay
// tool) passes a RangeRunner (common/worker_pool.h) to the code that has such a loop (the
// grid bank's M filters, grid_bank.h). Without one the loop runs on the caller's thread.
#pragma once

#include <cstddef>

namespace twinspin {

class RangeRunner {
 public:
  /// One part of the loop: items [begin, end) with the caller's context.
  using Body = void (*)(void* context, std::size_t begin, std::size_t end);

  virtual ~RangeRunner() = default;
  /// Calls body(context, b, e) over disjoint, non-empty ranges that cover [0, n), possibly
  /// at the same time on different threads, and returns when every call has returned. How
  /// [0, n) is split and which thread runs which range may differ from run to run, so body
  /// must do for each item what one call body(context, 0, n) would (items independent of
  /// each other): then the results do not depend on the runner. body must not throw.
  virtual void run(std::size_t n, Body body, void* context) = 0;
};

}  // namespace twinspin
