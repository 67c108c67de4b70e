// The gpsd client (gnss.source: gpsd): its own thread reads gpsd's JSON reports with libgps
// (gps_open, gps_stream WATCH_JSON, gps_waiting, gps_read), turns TPV reports into fixes
// (gpsd_fix.h) and keeps them for the fusion thread, which takes them (take()) through the
// same checks as the bus fixes. When gpsd goes away (restarted, stopped) the client closes
// the connection and tries again every gnss.gpsd.reconnect_s; every outcome is counted for
// Health.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>

#include <spdlog/logger.h>

#include "daemon/gpsd_fix.h"
#include "daemon/heartbeat.h"

namespace twinspin::daemon {

/// What Health shows of the client (a copy, taken under its lock).
struct GpsdStatus {
  bool connected = false;
  std::uint64_t connects = 0, connect_failures = 0, reports = 0, unusable = 0, read_errors = 0;
  std::uint64_t fixes = 0, queue_drops = 0;
  std::uint8_t fix_mode = 0;  // GNSS_FIX_* of the last TPV
  std::uint32_t satellites_used = 0, satellites_visible = 0;
  bool receive_time = false;  // the last fix: placed at its receive time - latency
};

class GpsdClient {
 public:
  GpsdClient(const GpsdOptions& options, std::shared_ptr<spdlog::logger> log);
  ~GpsdClient();
  GpsdClient(const GpsdClient&) = delete;
  GpsdClient& operator=(const GpsdClient&) = delete;

  void start();
  void stop();
  /// Calls f(fix) for each fix since the last call, oldest first (the fusion thread).
  template <class F>
  std::size_t take(F&& f) {
    // Only the first n are written and read: not zeroed on every call of the fusion loop.
    std::array<twinspin_bus_GnssFix, kQueue> out;  // NOLINT(cppcoreguidelines-pro-type-member-init)
    std::size_t n = 0;
    {
      const std::lock_guard lock(mutex_);
      for (; n < count_; ++n) out[n] = queue_[(head_ + n) % kQueue];
      head_ = (head_ + count_) % kQueue;
      count_ = 0;
    }
    for (std::size_t i = 0; i < n; ++i) f(out[i]);
    return n;
  }
  [[nodiscard]] GpsdStatus status() const;
  [[nodiscard]] const Heartbeat& heartbeat() const { return beat_; }

 private:
  static constexpr std::size_t kQueue = 32;  // fixes kept for the fusion thread (oldest dropped)
  void run();
  /// One connection, until it fails or stop; false when it could not be opened.
  bool session();
  void push_locked(const twinspin_bus_GnssFix& f);  // mutex_ held
  /// Waits up to s seconds, returning early on stop.
  void pause(double s);

  GpsdOptions options_;
  std::shared_ptr<spdlog::logger> log_;
  mutable std::mutex mutex_;
  std::array<twinspin_bus_GnssFix, kQueue> queue_{};
  std::size_t head_ = 0, count_ = 0;
  GpsdStatus status_;
  std::atomic<bool> stop_{false};
  Heartbeat beat_;
  std::thread thread_;
};

}  // namespace twinspin::daemon
