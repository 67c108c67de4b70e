// The sensor thread: reads synchronised samples from the backend, publishes their attitude
// when it can (EarlyPublisher) and hands them to the fusion thread through the SPSC queue.
// Real time: never blocks on the queue (a full queue drops its oldest sample). Virtual
// clock: waits for space, so nothing is lost.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>

#include <spdlog/logger.h>

#include "daemon/backends.h"
#include "daemon/heartbeat.h"
#include "daemon/spsc_queue.h"
#include "daemon/wakeup.h"

namespace twinspin::daemon {

/// One queue item: the sample and its CLOCK_MONOTONIC acquisition time, and a GNSS fix
/// of the backend's own receiver that came with it (SensorBackend::gnss).
struct StampedSample {
  SyncedSample sample;
  std::int64_t stamp_ns = 0;
  /// The sensor thread's count of the sample (0 first): the published samples carry it, so a
  /// sample the queue dropped shows as a gap in their sequence numbers (twinspinctl record).
  std::uint64_t seq = 0;
  bool has_gnss = false;
  GnssFix gnss;
  /// Set by EarlyPublisher::publish_first: the sample's first half ran in the sensor thread
  /// (FusionCore::publish_first), and whether the estimator placed it.
  bool published_first = false;
  bool placed = false;
};

using SampleQueue = SpscQueue<StampedSample>;

/// What the sensor thread does with a sample before it queues it: the attitude is published
/// from the thread that read the sample, without waiting for the fusion thread to wake up
/// (the "publish first"). Never blocks: false when it cannot run at once, and the
/// fusion thread then does it when it takes the sample from the queue.
class EarlyPublisher {
 public:
  virtual ~EarlyPublisher() = default;
  virtual bool publish_first(StampedSample& item) = 0;
};

class SensorThread {
 public:
  /// `early` (may be nullptr) is offered each sample before it is queued.
  SensorThread(SensorBackend& backend, SampleQueue& queue, Wakeup& wakeup, EarlyPublisher* early,
               std::shared_ptr<spdlog::logger> log);
  ~SensorThread();
  SensorThread(const SensorThread&) = delete;
  SensorThread& operator=(const SensorThread&) = delete;

  void start();
  void stop();
  /// True once the backend reported the end of its data (or failed).
  [[nodiscard]] bool finished() const { return finished_.load(); }
  [[nodiscard]] bool failed() const { return failed_.load(); }
  [[nodiscard]] const Heartbeat& heartbeat() const { return beat_; }
  [[nodiscard]] std::uint64_t samples() const { return samples_.load(std::memory_order_relaxed); }

 private:
  void run();

  SensorBackend& backend_;
  SampleQueue& queue_;
  Wakeup& wakeup_;
  EarlyPublisher* early_;
  std::shared_ptr<spdlog::logger> log_;
  std::atomic<bool> stop_{false}, finished_{false}, failed_{false};
  std::atomic<std::uint64_t> samples_{0};
  Heartbeat beat_;
  std::thread thread_;
};

}  // namespace twinspin::daemon
