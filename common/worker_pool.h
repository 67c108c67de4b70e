// A fixed set of threads that run the ranges of one loop at a time (fusion/range_runner.h):
// the grid bank's filters on several cores in the daemon and the replay tool.
//
// run() splits [0, n) into one contiguous range per thread (the caller's thread takes the
// first), starts the workers by bumping a generation counter and waits for them to count
// down. Between runs a worker spins for spin_wait, then sleeps on the counter (futex, C++20
// atomic wait), so a steady stream of runs (a replay) costs no wake-ups while a sparse one
// (the daemon at 100 Hz) costs no idle CPU beyond the spin.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <thread>
#include <vector>

#include "fusion/range_runner.h"

namespace twinspin {

class WorkerPool final : public RangeRunner {
 public:
  /// threads: the threads that share a run, the caller's included (1: no worker, run()
  /// calls body on the caller's thread).
  explicit WorkerPool(std::size_t threads, std::chrono::microseconds spin_wait = std::chrono::microseconds(200))
      : threads_(std::max<std::size_t>(threads, 1)), spin_wait_(spin_wait) {
    workers_.reserve(threads_ - 1);
    for (std::size_t i = 1; i < threads_; ++i) workers_.emplace_back([this, i] { work(i); });
  }
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;
  ~WorkerPool() override {
    stop_.store(true, std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release);
    generation_.notify_all();
    for (std::thread& t : workers_) t.join();
  }

  [[nodiscard]] std::size_t threads() const { return threads_; }

  void run(std::size_t n, Body body, void* context) override {
    if (n == 0) return;
    const std::size_t parts = std::min(threads_, n);
    if (parts == 1) {
      body(context, 0, n);
      return;
    }
    n_ = n;
    parts_ = parts;
    body_ = body;
    context_ = context;
    pending_.store(threads_ - 1, std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release);  // publishes the job above
    generation_.notify_all();
    body(context, 0, range_end(0));
    wait_while(pending_, [](std::size_t p) { return p != 0; });
  }

 private:
  [[nodiscard]] std::size_t range_end(std::size_t part) const { return (part + 1) * n_ / parts_; }

  void work(std::size_t index) {
    std::uint64_t seen = 0;
    for (;;) {
      seen = wait_while(generation_, [seen](std::uint64_t g) { return g == seen; });
      if (stop_.load(std::memory_order_relaxed)) return;
      if (index < parts_) body_(context_, index * n_ / parts_, range_end(index));
      if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) pending_.notify_one();
    }
  }

  /// Spins for spin_wait_ while busy(value), then sleeps on the atomic until it changes;
  /// returns the first value for which busy is false (acquire).
  template <typename T, typename Busy>
  T wait_while(const std::atomic<T>& a, Busy busy) const {
    T v = a.load(std::memory_order_acquire);
    if (!busy(v)) return v;
    const auto until = std::chrono::steady_clock::now() + spin_wait_;
    for (unsigned i = 0; busy(v); ++i) {
      if ((i & 63U) == 63U) {
        if (std::chrono::steady_clock::now() > until) {
          a.wait(v, std::memory_order_acquire);
        } else {
          std::this_thread::yield();  // a loaded machine: let the thread we wait for run
        }
      }
      v = a.load(std::memory_order_acquire);
    }
    return v;
  }

  const std::size_t threads_;
  const std::chrono::microseconds spin_wait_;
  std::vector<std::thread> workers_;
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<std::size_t> pending_{0};
  std::atomic<bool> stop_{false};
  // The job of the current generation: written by run() before the release that bumps
  // generation_, read by the workers after their acquire of it.
  std::size_t n_ = 0;
  std::size_t parts_ = 1;
  Body body_ = nullptr;
  void* context_ = nullptr;
};

}  // namespace twinspin
