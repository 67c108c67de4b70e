// A fixed set of threads that run the items of one loop at a time (fusion/range_runner.h):
// the grid bank's filters on several cores in the daemon and the replay tool.
//
// run() splits [0, n) into one contiguous part per thread (the caller's thread takes the
// first) and starts the workers by bumping a generation counter. Each thread claims the
// items of its own part one at a time from the part's front (so a filter stays on the core
// whose cache holds it), then what is left of the other parts from their backs. A worker
// that is late (descheduled on a loaded machine, or still waking up) therefore does not
// hold the run up: the caller does its items, and waits only for items a worker has
// already begun. Taking from the back keeps the assignment steady when one thread is
// steadily a little behind: the same last items of its part move, run after run, instead
// of every other one (a filter that changes cores brings its covariance with it, and
// that made a 2-thread replay's items cost 1.6x those of one thread). Between runs a worker
// spins for spin_wait, then sleeps on the counter (futex, C++20 atomic wait), so a steady
// stream of runs (a replay) costs no wake-ups while a sparse one (the daemon at 100 Hz)
// costs no idle CPU beyond the spin.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <thread>
#include <vector>

#include "fusion/range_runner.h"

namespace twinspin {

class WorkerPool final : public RangeRunner {
 public:
  /// threads: the threads that share a run, the caller's included (1: no worker, run()
  /// calls body on the caller's thread).
  explicit WorkerPool(std::size_t threads, std::chrono::microseconds spin_wait = std::chrono::microseconds(200))
      : threads_(std::max<std::size_t>(threads, 1)),
        spin_wait_(spin_wait),
        parts_state_(std::make_unique<Part[]>(threads_)) {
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

  /// Calls body(context, i, i + 1) once for every i in [0, n) (RangeRunner::run).
  void run(std::size_t n, Body body, void* context) override {
    if (n == 0) return;
    const std::size_t parts = std::min(threads_, n);
    if (parts == 1) {
      body(context, 0, n);
      return;
    }
    // No worker is inside a job here (the last run ended with active_ == 0 after open_ was
    // cleared, and a worker that arrives later sees open_ false and touches nothing).
    n_ = n;
    parts_ = parts;
    body_ = body;
    context_ = context;
    for (std::size_t p = 0; p < parts; ++p) {
      parts_state_[p].range.store(pack(part_begin(p), part_begin(p + 1)), std::memory_order_relaxed);
    }
    open_.store(true, std::memory_order_seq_cst);  // publishes the job above
    generation_.fetch_add(1, std::memory_order_release);
    generation_.notify_all();
    claim_and_run(0);
    // Every item is claimed now; wait for the ones workers are still running. The store and
    // the load below against a worker's increment of active_ and load of open_ (all
    // sequentially consistent): either this sees the worker inside, or the worker sees the
    // job closed.
    open_.store(false, std::memory_order_seq_cst);
    if (active_.load(std::memory_order_seq_cst) != 0) wait_while(active_, [](std::size_t a) { return a != 0; });
  }

 private:
  // A part's unclaimed items [front, back), packed in one word so that the owner (from the
  // front) and a thief (from the back) claim with one compare-exchange each.
  struct alignas(64) Part {
    std::atomic<std::uint64_t> range{0};
  };
  static constexpr std::uint64_t pack(std::uint64_t front, std::uint64_t back) { return front << 32U | back; }
  static constexpr std::size_t kNone = ~std::size_t{0};

  // For its first kPauseTime a spin only pauses the core (no system call): on idle cores
  // the other threads' items end within microseconds of each other, and a replay's serial
  // part between runs takes some 10 us (a system call on a VM with page-table isolation
  // also costs the TLB). Past it the spin yields so that on a loaded machine the thread
  // being waited for can run.
  static constexpr std::chrono::microseconds kPauseTime{30};

  static void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#elif defined(__aarch64__)
    asm volatile("yield" ::: "memory");
#endif
  }

  [[nodiscard]] std::size_t part_begin(std::size_t part) const { return part * n_ / parts_; }

  // The next item of part p from its front (owner) or back (thief); kNone when none is left.
  std::size_t claim(std::size_t p, bool front) {
    std::uint64_t v = parts_state_[p].range.load(std::memory_order_relaxed);
    for (;;) {
      const std::uint64_t f = v >> 32U, b = v & 0xffffffffU;
      if (f >= b) return kNone;
      const std::uint64_t next = front ? pack(f + 1, b) : pack(f, b - 1);
      if (parts_state_[p].range.compare_exchange_weak(v, next, std::memory_order_relaxed)) {
        return static_cast<std::size_t>(front ? f : b - 1);
      }
    }
  }

  // The items of part `own` first, then those left in the other parts.
  void claim_and_run(std::size_t own) {
    for (std::size_t k = 0; k < parts_; ++k) {
      const std::size_t p = (own + k) % parts_;
      for (std::size_t i = claim(p, k == 0); i != kNone; i = claim(p, k == 0)) body_(context_, i, i + 1);
    }
  }

  void work(std::size_t index) {
    std::uint64_t seen = 0;
    for (;;) {
      seen = wait_while(generation_, [seen](std::uint64_t g) { return g == seen; });
      if (stop_.load(std::memory_order_relaxed)) return;
      active_.fetch_add(1, std::memory_order_seq_cst);
      if (open_.load(std::memory_order_seq_cst)) claim_and_run(index % parts_);
      if (active_.fetch_sub(1, std::memory_order_acq_rel) == 1) active_.notify_one();
    }
  }

  /// Spins for spin_wait_ while busy(value), then sleeps on the atomic until it changes;
  /// returns the first value for which busy is false (acquire).
  template <typename T, typename Busy>
  T wait_while(const std::atomic<T>& a, Busy busy) const {
    T v = a.load(std::memory_order_acquire);
    if (!busy(v)) return v;
    const auto start = std::chrono::steady_clock::now();
    const auto until = start + spin_wait_, pause_until = start + std::min(kPauseTime, spin_wait_);
    for (unsigned i = 0; busy(v); ++i) {
      if ((i & 63U) == 63U) {
        const auto now = std::chrono::steady_clock::now();
        if (now > until) {
          a.wait(v, std::memory_order_acquire);
        } else if (now > pause_until) {
          std::this_thread::yield();  // a loaded machine: let the thread we wait for run
        }
      }
      cpu_relax();
      v = a.load(std::memory_order_acquire);
    }
    return v;
  }

  const std::size_t threads_;
  const std::chrono::microseconds spin_wait_;
  std::vector<std::thread> workers_;
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<bool> open_{false};       // a job's items may be claimed
  std::atomic<std::size_t> active_{0};  // workers inside claim_and_run (or about to check open_)
  std::atomic<bool> stop_{false};
  std::unique_ptr<Part[]> parts_state_;  // per part: its items not claimed yet
  // The job of the current run: written by run() before the release of open_, read by the
  // workers after their acquire of it.
  std::size_t n_ = 0;
  std::size_t parts_ = 1;
  Body body_ = nullptr;
  void* context_ = nullptr;
};

}  // namespace twinspin
