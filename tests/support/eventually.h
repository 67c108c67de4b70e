// Waiting for a condition in tests: a generous deadline instead of a fixed sleep.
#pragma once

#include <chrono>
#include <thread>

namespace twinspin::testing {

/// Polls until pred() or the timeout; true when pred() became true.
template <class Pred>
bool eventually(double timeout_s, Pred&& pred) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < until) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return pred();
}

}  // namespace twinspin::testing
