// A fixed-capacity ring buffer: no heap allocation, oldest element overwritten when full.
#pragma once

#include <array>
#include <cstddef>

namespace twinspin {

template <typename T, std::size_t Capacity>
class RingBuffer {
 public:
  void clear() {
    size_ = 0;
    head_ = 0;
  }
  void push(const T& v) {
    data_[head_] = v;
    head_ = (head_ + 1) % Capacity;
    if (size_ < Capacity) ++size_;
  }
  /// Drops the oldest element (none when empty).
  void pop_oldest() {
    if (size_ > 0) --size_;
  }
  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] static constexpr std::size_t capacity() { return Capacity; }
  /// i-th element counted from the oldest (0) to the newest (size() - 1).
  [[nodiscard]] const T& operator[](std::size_t i) const { return data_[(head_ + Capacity - size_ + i) % Capacity]; }
  [[nodiscard]] T& operator[](std::size_t i) { return data_[(head_ + Capacity - size_ + i) % Capacity]; }
  [[nodiscard]] const T& newest() const { return (*this)[size_ - 1]; }

 private:
  std::array<T, Capacity> data_{};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace twinspin
