// Edge events from GPIO lines through libgpiod 1.6 (C++ binding gpiod.hpp, kernel GPIO
// character device v1): both edges requested on each line, one event fd per line, epoll
// on the fds, events read straight from the fds into fixed buffers
// (gpiod_line_event_read_fd_multiple, 16 at a time: the kernel's per-line buffer) and
// merged by kernel time stamp. The kernel drops the *newest* events of a line whose
// buffer is full, silently: readers must read often and check what they decode.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "sensors/hw/edge_events.h"

namespace twinspin::hw {

class GpiodEdgeSource final : public EdgeEventSource {
 public:
  static constexpr std::size_t kMaxLines = 4;
  static constexpr std::size_t kKernelBuffer = 16;  // events per line (GPIO v1 uAPI)

  /// Requests `offsets` on `chip` ("gpiochip0", "/dev/gpiochip0" or a label) for both
  /// edges; throws std::runtime_error naming chip and offset when it cannot.
  GpiodEdgeSource(const std::string& chip, const std::vector<unsigned>& offsets, const std::string& consumer,
                  bool active_low = false);
  ~GpiodEdgeSource() override;
  GpiodEdgeSource(const GpiodEdgeSource&) = delete;
  GpiodEdgeSource& operator=(const GpiodEdgeSource&) = delete;

  std::size_t read(std::span<EdgeEvent> out, std::chrono::nanoseconds timeout) override;
  LineLevels levels() override;

  struct Impl;  // defined in the .cpp (keeps gpiod.hpp out of this header)

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace twinspin::hw
