#include "daemon/sensor_thread.h"

#include <chrono>

#include <sys/prctl.h>

namespace twinspin::daemon {

SensorThread::SensorThread(SensorBackend& backend, SampleQueue& queue, Wakeup& wakeup, EarlyPublisher* early,
                           std::shared_ptr<spdlog::logger> log)
    : backend_(backend), queue_(queue), wakeup_(wakeup), early_(early), log_(std::move(log)) {}

SensorThread::~SensorThread() { stop(); }

void SensorThread::start() {
  thread_ = std::thread([this] { run(); });
}

void SensorThread::stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

void SensorThread::run() {
  // A paced backend's sleep (pacer.h) ends when the sample is due, not up to the default
  // 50 us timer slack later (measured: the median from the due time to the sample in the
  // queue went from ~105 to ~50 us; it is part of the sample-to-subscriber latency).
  prctl(PR_SET_TIMERSLACK, 1UL);
  const bool virtual_clock = backend_.virtual_clock();
  StampedSample item;
  try {
    while (!stop_.load(std::memory_order_relaxed)) {
      beat_.beat();
      if (!backend_.read(item.sample, item.stamp_ns)) {
        log_->info("end of the sensor data after {} samples", samples_.load());
        break;
      }
      item.has_gnss = backend_.gnss(item.gnss);
      item.seq = samples_.load(std::memory_order_relaxed);
      item.published_first = early_ != nullptr && early_->publish_first(item);
      if (virtual_clock) {
        while (!queue_.try_push(item)) {
          if (stop_.load(std::memory_order_relaxed)) return;
          beat_.beat();
          std::this_thread::sleep_for(std::chrono::microseconds(200));
        }
      } else if (!queue_.push(item)) {
        log_->debug("sample queue full: dropped the oldest sample");
      }
      samples_.fetch_add(1, std::memory_order_relaxed);
      wakeup_.release();
    }
  } catch (const std::exception& e) {
    log_->error("sensor backend failed: {}", e.what());
    failed_.store(true);
  }
  finished_.store(true);
  wakeup_.release();
}

}  // namespace twinspin::daemon
