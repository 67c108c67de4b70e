// A bounded single-producer / single-consumer queue without locks and without
// allocation after construction. push() never blocks: on overflow it drops the OLDEST
// item (counted); try_push() refuses instead (the virtual-clock simulator waits, so an
// as-fast-as-possible run loses nothing).
//
// Dropping the oldest means the producer advances the consumer's index: both sides claim
// an item with a compare-exchange on `tail_`, and the consumer copies the item before it
// claims it, so the producer may drop (and rewrite) the very item being copied. Each slot
// therefore holds two buffers and one state word that both sides change only by
// compare-exchange: which buffer holds the slot's newest item (and which item that is),
// which buffer the consumer is copying, which one the producer is writing. The producer
// writes the buffer the consumer is not copying, the consumer copies only a buffer no one
// writes: no byte is ever written and read at the same time. A copy whose item was
// dropped meanwhile is discarded (the claim on `tail_` fails).
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <type_traits>

namespace twinspin::daemon {

// The indices sit on cache lines of their own (the padding is wanted).
template <class T>
class SpscQueue {  // NOLINT(clang-analyzer-optin.performance.Padding)
  static_assert(std::is_copy_assignable_v<T> && std::is_trivially_destructible_v<T>,
                "SpscQueue items are plain values");

 public:
  explicit SpscQueue(std::size_t capacity) : slots_(std::make_unique<Slot[]>(capacity)), capacity_(capacity) {}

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
    write(h, item);
    head_.store(h + 1, std::memory_order_release);
    return !dropped;
  }

  /// Producer: appends unless full (then false, nothing changes).
  bool try_push(const T& item) {
    const std::uint64_t h = head_.load(std::memory_order_relaxed);
    if (h - tail_.load(std::memory_order_acquire) >= capacity_) return false;
    write(h, item);
    head_.store(h + 1, std::memory_order_release);
    return true;
  }

  /// Consumer: the oldest item, false when empty.
  bool pop(T& out) {
    std::uint64_t t = tail_.load(std::memory_order_acquire);
    for (;;) {
      if (t == head_.load(std::memory_order_acquire)) return false;
      Slot& slot = slot_of(t);
      std::uint64_t s = slot.state.load(std::memory_order_acquire);
      const std::uint64_t newest = s & kNewestBuffer;
      if ((s >> kItemShift) != t + 1 || ((s & kWriting) != 0 && ((s & kWriteBuffer) != 0) == (newest != 0))) {
        // The slot holds a later item (or is being rewritten): item t was dropped.
        t = tail_.load(std::memory_order_acquire);
        continue;
      }
      if (!slot.state.compare_exchange_weak(s, s | kReading | (newest << kReadBufferShift), std::memory_order_acq_rel,
                                            std::memory_order_acquire))
        continue;
      out = slot.buffers[newest];
      slot.state.fetch_and(~(kReading | kReadBuffer), std::memory_order_acq_rel);
      if (tail_.compare_exchange_strong(t, t + 1, std::memory_order_acq_rel, std::memory_order_acquire)) return true;
      // Dropped while copied: t is now the oldest item left.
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
  // Slot state bits: the buffer with the newest item, the consumer copying (and which
  // buffer), the producer writing (and which buffer), above them the newest item's index + 1
  // (0: never written).
  static constexpr std::uint64_t kNewestBuffer = 1u << 0;
  static constexpr std::uint64_t kReading = 1u << 1;
  static constexpr int kReadBufferShift = 2;
  static constexpr std::uint64_t kReadBuffer = 1u << kReadBufferShift;
  static constexpr std::uint64_t kWriting = 1u << 3;
  static constexpr int kWriteBufferShift = 4;
  static constexpr std::uint64_t kWriteBuffer = 1u << kWriteBufferShift;
  static constexpr int kItemShift = 5;

  struct Slot {
    std::atomic<std::uint64_t> state{0};
    std::array<T, 2> buffers;  // indexed by a state bit
  };

  Slot& slot_of(std::uint64_t index) { return slots_[index % capacity_]; }

  /// Producer: item number h into its slot, in the buffer the consumer is not copying.
  void write(std::uint64_t h, const T& item) {
    Slot& slot = slot_of(h);
    std::uint64_t s = slot.state.load(std::memory_order_acquire);
    std::uint64_t w = 0;
    do {
      const std::uint64_t newest = s & kNewestBuffer;
      const bool reading_other = (s & kReading) != 0 && ((s >> kReadBufferShift) & 1u) != newest;
      // The other buffer, unless the consumer still copies it (an item older than the newest).
      w = reading_other ? newest : newest ^ 1u;
    } while (!slot.state.compare_exchange_weak(s, s | kWriting | (w << kWriteBufferShift), std::memory_order_acq_rel,
                                               std::memory_order_acquire));
    slot.buffers[w] = item;
    s |= kWriting | (w << kWriteBufferShift);
    // Publish: the new item in buffer w; the consumer's copying bits stay as they are.
    while (!slot.state.compare_exchange_weak(s, ((h + 1) << kItemShift) | (s & (kReading | kReadBuffer)) | w,
                                             std::memory_order_acq_rel, std::memory_order_acquire)) {
    }
  }

  std::unique_ptr<Slot[]> slots_;  // capacity slots, allocated once
  std::size_t capacity_;
  alignas(64) std::atomic<std::uint64_t> head_{0};  // next index to write (producer)
  alignas(64) std::atomic<std::uint64_t> tail_{0};  // next index to read
  std::atomic<std::uint64_t> drops_{0};
};

}  // namespace twinspin::daemon
