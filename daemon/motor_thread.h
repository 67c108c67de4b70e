// The motor thread: at motor.rate_hz, evaluates the table modulation law (MODEL.md §1)
// and hands the targets to the motor backend; stops the tables on request (command,
// fault, shutdown). The law's clock pauses while the tables are stopped, so a restart
// continues from the angles where they stopped. On request (TableLaws, from the fusion
// thread) the law changes — a constant rate for an encoder calibration, then the
// modulation again — with the targets continuing from the angles of the change.
//
// A backend that fails (throws, or reports a fault()) is told to stop once, then left
// alone: the thread keeps beating, the tables count as stopped and failed() /
// failure() say why (Health motor: state lost, failure driver_failed; the log has the
// text). The daemon runs on without the tables.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <spdlog/logger.h>

#include "daemon/backends.h"
#include "daemon/heartbeat.h"
#include "motor/modulation_law.h"
#include "twinspin.h"  // MotorHealth

namespace twinspin::daemon {

class MotorThread final : public TableLaws {
 public:
  MotorThread(MotorBackend& backend, motor::ModulationLaw law_a, motor::ModulationLaw law_b, double rate_hz,
              std::shared_ptr<spdlog::logger> log);
  ~MotorThread() override;
  MotorThread(const MotorThread&) = delete;
  MotorThread& operator=(const MotorThread&) = delete;

  void start();
  /// Ends the thread; the tables are stopped first.
  void stop();
  /// Request the tables to run or stop (any thread).
  void set_tables(bool running) { want_running_.store(running); }
  /// Stops the tables and waits up to timeout_s for the backend to confirm; true if it did.
  bool stop_tables(double timeout_s);
  /// True once the backend failed (any thread).
  [[nodiscard]] bool failed() const { return failed_.load(); }
  /// What failed ("" while nothing did).
  [[nodiscard]] std::string failure() const;
  /// Health's motor section.
  [[nodiscard]] twinspin_bus_MotorHealth health() const;
  [[nodiscard]] const Heartbeat& heartbeat() const { return beat_; }
  [[nodiscard]] MotorBackend& backend() { return backend_; }
  void constant_rate(double rate) override;
  void modulate() override;

 private:
  void run();
  /// One period's work on the backend; throws what the backend throws.
  void cycle(double& law_t, bool& running);
  void fail(const std::string& why);
  void request(const motor::ModulationLaw& a, const motor::ModulationLaw& b);

  MotorBackend& backend_;
  const motor::ModulationLaw modulation_a_, modulation_b_;  // the configured law
  motor::ModulationLaw law_a_, law_b_;                      // in effect (motor thread only)
  double offset_a_ = 0.0, offset_b_ = 0.0;                  // rad, added to the law's angle
  std::mutex request_mutex_;
  std::atomic<bool> request_pending_{false};
  motor::ModulationLaw request_a_, request_b_;
  double period_s_;
  std::shared_ptr<spdlog::logger> log_;
  std::atomic<bool> stop_{false}, want_running_{true}, failed_{false};
  mutable std::mutex failure_mutex_;
  std::string failure_;  // under failure_mutex_
  Heartbeat beat_;
  std::thread thread_;
};

}  // namespace twinspin::daemon
