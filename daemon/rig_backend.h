// The rig's drivers as the daemon's sensor and motor backends, over an hw::HwBackend: the
// rig's devices (i2c-dev, libgpiod) or the emulated rig (sensors/hw/emulated_hw.h) — the
// same code, only the kernel calls differ. One RigHardware is shared by both halves and
// touched by the sensor thread only: it polls both MPU6050 drivers, drains both encoders
// into their quadrature decoders, aligns the rows (SampleAligner) on the hardware's one
// time base (CLOCK_MONOTONIC on the rig) and runs both TableControllers at kControlHz
// on the encoders it has just read. The motor half only posts requests (run or stop, new
// laws) and reads what the sensor half published (atomics; the fault text under a mutex).
//
// Tables: homing on the encoder index at the first start, then the configured law
// (DaemonConfig::tables) within the profile's limits; a law change goes through the same
// limits. A stall stops the table (Health: motor degraded, failure stalled, stalls and
// missed steps counted); it is started again after rig.stall_retry_s. Homing that fails
// or a controller fault (encoder not finite, a step generator gone) is the backend's
// fault(): the motor thread stops the tables for good and Health says driver failed.
#pragma once

#include <array>
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <spdlog/logger.h>

#include "config/table_law.h"
#include "daemon/backends.h"
#include "daemon/pacer.h"
#include "daemon/realtime.h"
#include "daemon/rig_config.h"
#include "motor/table_controller.h"
#include "sensors/hw/hw_backend.h"
#include "sensors/hw/mpu6050_driver.h"
#include "sensors/hw/quadrature_decoder.h"
#include "sensors/hw/sample_aligner.h"

namespace twinspin::daemon {

struct RigSetup {
  RigConfig rig;
  config::TableLaws laws;
  bool emulated = false;                          // Health says "emulated rig"; no real-time scheduling
  bool drive_tables = true;                       // false (motor.backend: none): the tables are driven elsewhere
  double time_scale = 1.0;                        // emulated: paced against CLOCK_MONOTONIC (0: virtual clock)
  double duration_s = 0.0;                        // emulated: the end of the data (0: none)
  std::function<void(double run_t)> before_step;  // emulated: the fault schedule
};

class RigHardware {
 public:
  static constexpr double kControlHz = 200.0;  // table controller updates, on the hardware's clock
  static constexpr double kPollS = 1e-3;       // the sensor loop's longest wait between polls (INT edges end it)

  /// Starts both IMU drivers (an IMU that does not answer is logged, naming bus, address
  /// and wiring, and retried by its driver).
  RigHardware(std::unique_ptr<hw::HwBackend> hw, RigSetup setup, std::shared_ptr<spdlog::logger> log);

  // ---- the sensor half (the sensor thread) ---------------------------------------------
  /// The next aligned row, t on the run's time (s since the start); false at the end.
  bool next(SyncedSample& row, std::int64_t& stamp_ns);
  [[nodiscard]] SensorCounters counters() const;
  [[nodiscard]] std::uint8_t realtime_code() const { return realtime_.load(); }
  [[nodiscard]] const RigSetup& setup() const { return setup_; }
  [[nodiscard]] hw::HwBackend& hardware() { return *hw_; }

  // ---- the motor half (the motor thread) -----------------------------------------------
  std::atomic<bool> tables_requested{true};
  void request_laws(const motor::ModulationLaw& a, const motor::ModulationLaw& b);
  [[nodiscard]] bool tables_running() const { return tables_running_.load(); }
  [[nodiscard]] MotorCounters motor_counters() const;
  [[nodiscard]] std::string fault() const;

 private:
  void step();
  void read_imus(double now);
  void read_encoders(double now);
  void control(double now);
  void control_table(int i, const motor::EncoderReading& r, bool want, double now);
  void publish_counters();

  std::unique_ptr<hw::HwBackend> hw_;
  RigSetup setup_;
  std::shared_ptr<spdlog::logger> log_;
  std::array<std::unique_ptr<hw::Mpu6050Driver>, 2> imus_;
  std::array<hw::QuadratureDecoder, 2> decoders_;
  hw::SampleAligner aligner_;
  std::array<std::unique_ptr<motor::TableController>, 2> tables_;
  std::array<bool, 2> started_{}, homed_{}, stall_seen_{};
  std::array<double, 2> retry_at_{};
  double t0_ = 0.0;  // the hardware clock at the start: run time 0
  double next_control_ = 0.0;
  std::optional<Pacer> pacer_;
  std::array<SyncedSample, 64> rows_{};
  std::size_t row_count_ = 0, row_pos_ = 0;
  bool realtime_tried_ = false;
  bool rows_started_ = false;  // both encoders have seen their index
  std::atomic<std::uint8_t> realtime_{0};

  std::mutex laws_mutex_;
  std::atomic<bool> laws_pending_{false};
  motor::ModulationLaw pending_a_, pending_b_;

  std::atomic<bool> tables_running_{false}, stalled_{false};
  std::atomic<std::uint64_t> stalls_{0}, missed_steps_{0};
  std::array<std::atomic<std::uint64_t>, 2> overflows_{}, bus_errors_{}, lost_counts_{}, lost_events_{};
  mutable std::mutex fault_mutex_;
  std::string fault_;
};

class RigSensors final : public SensorBackend {
 public:
  explicit RigSensors(std::shared_ptr<RigHardware> rig) : rig_(std::move(rig)) {}
  bool read(SyncedSample& sample, std::int64_t& stamp_ns) override { return rig_->next(sample, stamp_ns); }
  [[nodiscard]] bool virtual_clock() const override {
    return rig_->setup().emulated && rig_->setup().time_scale == 0.0;
  }
  [[nodiscard]] SensorCounters counters() const override { return rig_->counters(); }
  [[nodiscard]] std::string describe() const override;
  [[nodiscard]] std::uint8_t kind() const override;
  [[nodiscard]] std::uint8_t realtime() const override { return rig_->realtime_code(); }

 private:
  std::shared_ptr<RigHardware> rig_;
};

class RigMotor final : public MotorBackend {
 public:
  explicit RigMotor(std::shared_ptr<RigHardware> rig) : rig_(std::move(rig)) {}
  /// The controllers follow the law themselves (on the encoders, within the limits).
  void drive(double /*phi_a*/, double /*rate_a*/, double /*phi_b*/, double /*rate_b*/) override {}
  void set_running(bool running) override { rig_->tables_requested.store(running); }
  void laws_changed(const motor::ModulationLaw& a, const motor::ModulationLaw& b) override { rig_->request_laws(a, b); }
  [[nodiscard]] bool running() const override { return rig_->tables_running(); }
  [[nodiscard]] std::uint64_t faults() const override { return rig_->motor_counters().stalls; }
  [[nodiscard]] std::string fault() const override { return rig_->fault(); }
  [[nodiscard]] MotorCounters counters() const override { return rig_->motor_counters(); }
  [[nodiscard]] std::string describe() const override;

 private:
  std::shared_ptr<RigHardware> rig_;
};

}  // namespace twinspin::daemon
