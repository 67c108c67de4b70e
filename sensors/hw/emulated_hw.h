// The emulated rig as an HwBackend: two register-level MPU6050s on an emulated I2C bus,
// two simulated tables (motor/simulated_table.h) stepped by the same step-generator calls
// as the rig's, and two encoder emulators fed with the tables' true angles, all on one
// virtual clock. What the IMUs feel comes from an EmulatedMotion (the body's motion and the
// tables' true angles and rates); without one, a still rig on a level bench. Faults can be
// set at construction (emulated_faults()) and switched on and off while it runs
// (scheduled_faults()).
#pragma once

#include <array>
#include <memory>
#include <set>
#include <string>

#include "motor/simulated_table.h"
#include "sensors/hw/encoder_emulator.h"
#include "sensors/hw/hw_backend.h"
#include "sensors/hw/mpu6050_emulator.h"

namespace twinspin::hw {

/// A table's recent true angle, for the IMU's truth over a sample interval.
class TableTrack {
 public:
  static constexpr std::size_t kSize = 1024;  // 0.2 s at the emulation's 0.2 ms step
  void record(double t, double angle);
  /// Linear between the recorded instants; the oldest or newest value outside them.
  [[nodiscard]] double angle(double t) const;

 private:
  struct Point {
    double t, angle;
  };
  [[nodiscard]] const Point& at(std::size_t i) const { return points_[(head_ + kSize - size_ + i) % kSize]; }
  std::array<Point, kSize> points_{};
  std::size_t head_ = 0, size_ = 0;
};

/// What IMU A (imu 0) or B (imu 1) feels over (t0, t1], in its sensor axes; t is the
/// emulation's run time (s since it was opened); `table` is the IMU's table.
class EmulatedMotion {
 public:
  virtual ~EmulatedMotion() = default;
  [[nodiscard]] virtual ImuTruth imu(int imu, double t0, double t1, const TableTrack& table) const = 0;
};

struct EmulatedHwOptions {
  std::set<std::string> faults;                     // from the start: names from emulated_faults()
  std::array<double, 2> table_start_rad{0.0, 0.0};  // true table angles at the start (the index is at 0)
  std::shared_ptr<const EmulatedMotion> motion;     // null: still on a level bench
  double step_s = 2e-4;                             // the emulation's time step
};

/// Faults that can be switched while the emulation runs: imu_{a,b}_nack (the chip stops
/// acknowledging), imu_{a,b}_fifo_overflow (its FIFO overflows as the fault starts),
/// table_{a,b}_jammed, encoder_{a,b}_drops (1 % of the edges lost).
const std::set<std::string>& scheduled_faults();

class EmulatedHw final : public HwBackend {
 public:
  EmulatedHw(const HardwareConfig& config, EmulatedHwOptions options);
  I2cBus& i2c() override { return bus_; }
  [[nodiscard]] const Clock& clock() const override { return clock_; }
  std::optional<double> data_ready(int imu) override;
  motor::StepGenerator& stepper(int table) override { return *tables_[table]; }
  EdgeEventSource& encoder(int table) override { return *encoders_[table]; }
  void wait(double dt) override;
  [[nodiscard]] const char* kind() const override { return "emulated"; }

  /// Switches a fault of scheduled_faults() on or off (std::invalid_argument for others).
  void set_fault(const std::string& name, bool on);
  /// Run time (s) of the virtual clock's now.
  [[nodiscard]] double run_time() const { return clock_.now() - kStart; }
  [[nodiscard]] double start_time() const { return kStart; }
  [[nodiscard]] const motor::SimulatedTable& table(int i) const { return *tables_[i]; }

 private:
  static constexpr double kStart = 1000.0;  // the virtual clock's time at the start, s
  [[nodiscard]] double table_angle(int i) const { return reverse_[i] ? -tables_[i]->angle() : tables_[i]->angle(); }

  EmulatedHwOptions opt_;
  VirtualClock clock_{kStart};
  EmulatedI2cBus bus_;
  std::array<std::unique_ptr<Mpu6050Emulator>, 2> imus_;
  std::array<bool, 2> wired_{};
  std::array<std::unique_ptr<motor::SimulatedTable>, 2> tables_;
  std::array<TableTrack, 2> tracks_;
  std::array<bool, 2> reverse_{};
  std::array<std::unique_ptr<EncoderEmulator>, 2> encoders_;
};

}  // namespace twinspin::hw
