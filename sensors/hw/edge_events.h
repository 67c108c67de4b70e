// Edge events of a few GPIO input lines (the encoder's A, B and index; an IMU's INT), as
// libgpiod 1.6 delivers them: a kernel time stamp (CLOCK_MONOTONIC, taken in the hard
// IRQ since Linux 5.7) and the line's level as the kernel read it after the edge — which
// is wrong when the next edge came before the read, so consumers decode levels and treat
// the event as "this line changed around this time".
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>

namespace twinspin::hw {

struct EdgeEvent {
  std::int64_t t_ns = 0;  // CLOCK_MONOTONIC, ns
  std::uint8_t line = 0;  // index of the line in the source's request order
  bool level = false;     // the level reported with the edge (rising: true)
};

/// The levels of all the source's lines read at one time; bit i is line i.
struct LineLevels {
  std::int64_t t_ns = 0;
  std::uint8_t bits = 0;
  [[nodiscard]] bool level(std::uint8_t line) const { return ((bits >> line) & 1U) != 0; }
};

class EdgeEventSource {
 public:
  virtual ~EdgeEventSource() = default;
  /// Waits up to `timeout` for events, then writes at most out.size() of those pending,
  /// merged over the lines by time stamp, oldest first. Returns how many.
  virtual std::size_t read(std::span<EdgeEvent> out, std::chrono::nanoseconds timeout) = 0;
  /// Reads the lines' levels now.
  virtual LineLevels levels() = 0;
};

inline double seconds(std::int64_t t_ns) { return 1e-9 * static_cast<double>(t_ns); }
inline std::int64_t nanoseconds(double t_s) { return static_cast<std::int64_t>(t_s * 1e9 + (t_s >= 0 ? 0.5 : -0.5)); }

}  // namespace twinspin::hw
