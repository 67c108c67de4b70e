// The IMUs' data-ready (INT) lines: the kernel time of each IMU's latest rising edge (the
// sample's stamp, Mpu6050Driver::poll), and a wait that ends at the next edge, so the
// rig's sensor loop reads a sample when the chip has it instead of on its next poll.
#pragma once

#include <array>
#include <memory>
#include <optional>

#include "sensors/hw/clock.h"
#include "sensors/hw/edge_events.h"

namespace twinspin::hw {

class DataReadyLines {
 public:
  /// `source` delivers the lines' edges (GpiodEdgeSource on the rig); line_of_imu[i] is
  /// IMU i's line index in it, -1 when its INT is not wired. `clock` is the edges' time
  /// base (CLOCK_MONOTONIC on the rig).
  DataReadyLines(std::unique_ptr<EdgeEventSource> source, std::array<int, 2> line_of_imu, const Clock& clock);

  /// The latest rising edge of IMU `imu`'s line (s), after reading what is pending; none
  /// when the line is not wired or has had no edge yet.
  std::optional<double> latest(int imu);
  /// Blocks until the next rising edge of a wired line or until dt (s) has passed,
  /// whichever is first (falling edges do not end it). Returns whether an edge came.
  bool wait(double dt);

 private:
  // Reads the events pending after waiting up to `timeout_s` for the first: whether any
  // came, and whether a rising edge of a wired line was among them.
  struct Taken {
    bool any = false;
    bool rising = false;
  };
  Taken take(double timeout_s);

  std::unique_ptr<EdgeEventSource> source_;
  std::array<int, 2> line_of_imu_;
  const Clock& clock_;
  std::array<std::optional<double>, 2> latest_{};
};

}  // namespace twinspin::hw
