#include "sensors/hw/data_ready_lines.h"

#include <chrono>
#include <utility>

namespace twinspin::hw {

DataReadyLines::DataReadyLines(std::unique_ptr<EdgeEventSource> source, std::array<int, 2> line_of_imu,
                               const Clock& clock)
    : source_(std::move(source)), line_of_imu_(line_of_imu), clock_(clock) {}

std::optional<double> DataReadyLines::latest(int imu) {
  if (line_of_imu_.at(imu) < 0) return std::nullopt;
  take(0.0);
  return latest_.at(imu);
}

bool DataReadyLines::wait(double dt) {
  const double until = clock_.now() + dt;
  double left = dt;
  while (left > 0.0) {
    const Taken t = take(left);
    if (t.rising) return true;
    if (!t.any) return false;  // the source waited out the time left
    left = until - clock_.now();
  }
  return false;
}

DataReadyLines::Taken DataReadyLines::take(double timeout_s) {
  std::array<EdgeEvent, 32> ev{};
  Taken t;
  auto timeout = std::chrono::nanoseconds(nanoseconds(timeout_s));
  for (std::size_t n = 0; (n = source_->read(ev, timeout)) > 0; timeout = std::chrono::nanoseconds(0)) {
    t.any = true;
    for (std::size_t i = 0; i < n; ++i) {
      if (!ev.at(i).level) continue;  // rising edges: data ready
      for (std::size_t k = 0; k < line_of_imu_.size(); ++k) {
        if (line_of_imu_.at(k) == ev.at(i).line) {
          latest_.at(k) = seconds(ev.at(i).t_ns);
          t.rising = true;
        }
      }
    }
  }
  return t;
}

}  // namespace twinspin::hw
