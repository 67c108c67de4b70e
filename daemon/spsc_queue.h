// A bounded single-producer / single-consumer queue without locks and without
// allocation after construction. push() never blocks: on overflow it drops the OLDEST
// item (counted); try_push() refuses instead (the virtual-clock simulator waits, so an
// as-fast-as-possible run loses nothing).
//
// Dropping the oldest means the producer advances the consumer's index. Both sides
// therefore claim an item with a compare-exchange on `tail_`: the consumer copies the
// slot and then claims it; when the producer dropped that item meanwhile, the claim fails
// and the (possibly half-overwritten) copy is discarded. T must be a plain value whose
// copy never allocates (SyncedSample: doubles and bools in Eigen fixed-size vectors).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace twinspin::daemon {

// The indices sit on cache lines of their own (the padding is wanted).
template <class T>
class SpscQueue {  // NOLINT(clang-analyzer-optin.performance.Padding)
  static_assert(std::is_copy_assignable_v<T> && std::is_trivially_destructible_v<T>,
                "SpscQueue items are plain values");

 public:
  explicit SpscQueue(std::size_t capacity) : slots_(capacity), capacity_(capacity) {}

  /// Producer: appends; when full the oldest item is dropped first. False when it dropped.
  bool push(const T& item) {
    const std::uint64_t h = head_.load(std::memory_order_relaxed);
    std::uint64_t t = tail_.load(std::memory_order_acquire);
    bool dropped = false;
    while (h - t >= capacity_) {
      if (tail_.compare_exchange_weak(t, t + 1, std::memory_order_acq_rel, std::memory_order_acquire)) {
        drops_.fetch_add(1, std::memory_order_relaxed);
        dropped = true;
        break;
      }
    }
    slots_[h % capacity_] = item;
    head_.store(h + 1, std::memory_order_release);
    return !dropped;
  }

  /// Producer: appends unless full (then false, nothing changes).
  bool try_push(const T& item) {
    const std::uint64_t h = head_.load(std::memory_order_relaxed);
    if (h - tail_.load(std::memory_order_acquire) >= capacity_) return false;
    slots_[h % capacity_] = item;
    head_.store(h + 1, std::memory_order_release);
    return true;
  }

  /// Consumer: the oldest item, false when empty.
  bool pop(T& out) {
    std::uint64_t t = tail_.load(std::memory_order_acquire);
    for (;;) {
      if (t == head_.load(std::memory_order_acquire)) return false;
      out = slots_[t % capacity_];
      if (tail_.compare_exchange_weak(t, t + 1, std::memory_order_acq_rel, std::memory_order_acquire)) return true;
    }
  }

  [[nodiscard]] std::size_t size() const {
    const std::uint64_t t = tail_.load(std::memory_order_acquire);
    const std::uint64_t h = head_.load(std::memory_order_acquire);
    return static_cast<std::size_t>(h > t ? h - t : 0);
  }
  [[nodiscard]] std::size_t capacity() const { return capacity_; }
  [[nodiscard]] std::uint64_t drops() const { return drops_.load(std::memory_order_relaxed); }

 private:
  std::vector<T> slots_;
  std::size_t capacity_;
  alignas(64) std::atomic<std::uint64_t> head_{0};  // next index to write (producer)
  alignas(64) std::atomic<std::uint64_t> tail_{0};  // next index to read
  std::atomic<std::uint64_t> drops_{0};
};

}  // namespace twinspin::daemon
