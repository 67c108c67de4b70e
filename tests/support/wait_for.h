// Waiting for a condition another thread makes true, with a generous deadline (never a
// fixed sleep standing in for it).
#pragma once

#include <chrono>
#include <thread>

namespace twinspin::testing {

/// Polls done() every millisecond until it is true (true) or timeout_s passed (false).
template <class F>
bool wait_for(F&& done, double timeout_s = 20.0) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!done()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

}  // namespace twinspin::testing
