// A register-level MPU6050 (register map rev 4.2) on an emulated I²C bus, the way
// ArduPilot's SITL fakes Invensense parts at the transfer level (SIM_Invensense_v3.h):
// the register file, DEVICE_RESET, SLEEP, the sample-rate divider and DLPF timing on the
// chip's own (drifting) oscillator, quantisation at the configured ranges, the 1 KiB FIFO
// (overflow loses the oldest bytes and sets INT_STATUS 0x10; reading it empty repeats the
// last byte), data-ready edges, and injectable NACKs, stuck bus and corrupted registers.
//
// Time: the emulator runs on a VirtualClock; every transfer on EmulatedI2cBus advances
// that clock by the transfer's duration at the bus bit rate.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "fusion/frames.h"
#include "sensors/hw/clock.h"
#include "sensors/hw/i2c_bus.h"
#include "sensors/hw/mpu6050_registers.h"

namespace twinspin::hw {

/// What the sensor "feels" over an interval, in its own axes.
struct ImuTruth {
  Vec3 gyro = Vec3::Zero();  // rad/s, mean over the interval
  Vec3 acc = Vec3::Zero();   // m/s^2, mean over the interval
  double temp_c = 25.0;      // degC
};
/// Mean over (t0, t1] of host time.
using ImuTruthFn = std::function<ImuTruth(double t0, double t1)>;

struct Mpu6050EmulatorOptions {
  std::uint8_t who_am_i = mpu6050::kWhoAmIGenuine;  // clones answer 0x70 or 0x98
  double clock_scale = 1.0;                         // chip oscillator / nominal: 1.02 runs 2 % fast
  double clock_drift_per_s = 0.0;                   // d(clock_scale)/dt, 1/s (temperature drift)
  double reset_duration_s = 0.1;                    // NACKs for this long after DEVICE_RESET
  bool model_dlpf_delay = true;                     // samples lag the truth by the DLPF group delay
};

class Mpu6050Emulator {
 public:
  Mpu6050Emulator(const Clock& clock, Mpu6050EmulatorOptions options, ImuTruthFn truth);

  // ---- register access, as the emulated bus calls it ---------------------------------
  I2cResult read(std::uint8_t reg, std::span<std::uint8_t> out);
  I2cResult write(std::uint8_t reg, std::uint8_t value);
  /// Generates every sample due up to the clock's now.
  void catch_up();

  // ---- fault injection -----------------------------------------------------------------
  /// The device stops acknowledging (unplugged, brown-out) until cleared.
  void set_absent(bool absent) { absent_ = absent; }
  /// The next n transfers to this device fail with `status`.
  void fail_next(int n, I2cStatus status = I2cStatus::kNack) {
    fail_next_ = n;
    fail_status_ = status;
  }
  /// Overwrites a register behind the driver's back (a glitch or a silent reset).
  void corrupt_register(std::uint8_t reg, std::uint8_t value) { regs_[reg] = value; }
  /// A silent power-on reset (brown-out): registers to their defaults, FIFO cleared.
  void power_cycle();
  /// The FIFO as a reader that came too late finds it: filled past its size with copies of
  /// the newest bytes (the oldest lost, INT_STATUS overflow set).
  void overflow_fifo();

  // ---- inspection ----------------------------------------------------------------------
  [[nodiscard]] std::uint8_t reg(std::uint8_t r) const { return regs_[r]; }
  [[nodiscard]] std::size_t fifo_count() const { return fifo_count_; }
  /// Host time of the last data-ready edge on the INT line (when INT_ENABLE has it).
  [[nodiscard]] std::optional<double> last_data_ready() const { return last_drdy_; }
  [[nodiscard]] std::uint64_t samples_generated() const { return samples_; }
  [[nodiscard]] std::uint64_t fifo_bytes_lost() const { return fifo_bytes_lost_; }
  /// Host time of the next sample (for tests that step to sample instants).
  [[nodiscard]] double next_sample_time() const { return next_sample_t_; }
  /// Host-time sample period at the current configuration and oscillator.
  [[nodiscard]] double sample_period() const;
  /// History of the last 4096 sample instants (host time) for checking time stamps.
  [[nodiscard]] double sample_time(std::uint64_t index) const;

 private:
  void reset_registers();
  void restart_sampling(double t);
  void generate_sample(double t);
  void fifo_push(std::uint8_t b);
  void write_be16(std::uint8_t reg, double value, double lsb_per_unit);
  [[nodiscard]] bool awake() const;

  const Clock& clock_;
  Mpu6050EmulatorOptions opt_;
  ImuTruthFn truth_;
  std::array<std::uint8_t, 128> regs_{};
  std::array<std::uint8_t, mpu6050::kFifoSize> fifo_{};
  std::size_t fifo_head_ = 0;  // index of the oldest byte
  std::size_t fifo_count_ = 0;
  std::uint8_t fifo_last_read_ = 0;
  double reset_until_ = -1e300;
  double next_sample_t_ = 1e300;
  double t_created_;
  std::optional<double> last_drdy_;
  std::uint64_t samples_ = 0;
  std::uint64_t fifo_bytes_lost_ = 0;
  std::array<double, 4096> sample_times_{};
  bool absent_ = false;
  int fail_next_ = 0;
  I2cStatus fail_status_ = I2cStatus::kNack;
};

/// An I²C bus with emulated devices on it; each transfer advances the virtual clock by
/// (address + register + data bytes) × 9 bits at the bit rate.
class EmulatedI2cBus final : public I2cBus {
 public:
  explicit EmulatedI2cBus(VirtualClock& clock, double bit_rate_hz = 400e3, std::string name = "emulated-i2c");
  void attach(std::uint8_t address, Mpu6050Emulator& device) { devices_[address] = &device; }
  /// SDA held low by a confused slave: every transfer times out (bus error) until cleared.
  void set_stuck(bool stuck) { stuck_ = stuck; }
  [[nodiscard]] std::uint64_t transfers() const { return transfers_; }

  I2cResult read_registers(std::uint8_t address, std::uint8_t reg, std::span<std::uint8_t> out) override;
  I2cResult write_register(std::uint8_t address, std::uint8_t reg, std::uint8_t value) override;
  [[nodiscard]] const std::string& name() const override { return name_; }

 private:
  Mpu6050Emulator* find(std::uint8_t address);
  I2cResult begin(std::uint8_t address, std::size_t bytes, Mpu6050Emulator** dev);

  VirtualClock& clock_;
  double bit_rate_hz_;
  std::string name_;
  std::map<std::uint8_t, Mpu6050Emulator*> devices_;
  bool stuck_ = false;
  std::uint64_t transfers_ = 0;
};

}  // namespace twinspin::hw
