// MPU6050 driver over an I2cBus: initialisation, FIFO reads, scaling to SI in the sensor
// axes, time stamps (sample_clock.h) and recovery in the manner of PX4's
// InvenSense_MPU6050 driver:
//  * FIFO_COUNT is always read before the FIFO, and only whole 14-byte frames are read
//    (reading an empty FIFO repeats its last byte); a count that is not a whole number of
//    frames means the FIFO lost sync and is reset.
//  * INT_STATUS bit 4 (overflow) → FIFO reset, counted, time-stamp continuity broken.
//  * A bus error → retry after a back-off that doubles up to a limit; the FIFO is reset
//    after a failed FIFO read (bytes may have been consumed).
//  * One configuration register is read back every readback_interval_s (round robin);
//    a mismatch (silent reset, glitch) triggers a full re-initialisation.
//  * After max_consecutive_failures failures in a row, or a failed re-initialisation,
//    the device is "lost": it is re-initialised (WHO_AM_I again) every reinit_interval_s
//    until it answers. The other IMU's driver is independent and keeps running.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "sensors/hw/clock.h"
#include "sensors/hw/i2c_bus.h"
#include "sensors/hw/imu_sample.h"
#include "sensors/hw/imu_source.h"
#include "sensors/hw/mpu6050_registers.h"
#include "sensors/hw/sample_clock.h"

namespace spdlog {
class logger;
}

namespace twinspin::hw {

/// 0x68 (genuine), 0x70 and 0x98 (clones that behave alike).
std::vector<std::uint8_t> default_accepted_who_am_i();

struct Mpu6050Options {
  std::string name = "imu";     // for messages ("imu_a")
  std::uint8_t address = 0x68;  // 7-bit: 0x68 (AD0 low) or 0x69
  std::vector<std::uint8_t> accepted_who_am_i = default_accepted_who_am_i();
  int dlpf_cfg = 3;                    // CONFIG DLPF_CFG 0..6 (3: 42 Hz, 4.8 ms)
  int sample_rate_div = 9;             // SMPLRT_DIV: 1 kHz / (1 + 9) = 100 Hz
  int gyro_range_dps = 500;            // 250, 500, 1000, 2000
  int accel_range_g = 4;               // 2, 4, 8, 16
  int max_frames_per_read = 8;         // frames per FIFO transfer (ArduPilot reads few on I2C)
  bool stamp_dlpf_delay = true;        // subtract the DLPF group delay from the stamps
  double readback_interval_s = 0.1;    // one config register checked this often (PX4: 100 ms)
  int max_consecutive_failures = 10;   // then "lost" (PX4: > 10)
  double backoff_initial_s = 1e-3;     // first retry delay after a bus error
  double backoff_max_s = 0.1;          // back-off limit
  double reinit_interval_s = 0.5;      // while lost, try a full init this often
  double reset_wait_s = 0.1;           // after DEVICE_RESET (product specification: 100 ms)
  double data_timeout_periods = 20.0;  // no frame for this many periods counts as a failure
  SampleClockOptions clock;
};

/// The sample period the options ask for: (1 + SMPLRT_DIV) / gyro output rate, s.
double nominal_period_s(const Mpu6050Options& o);

enum class Mpu6050State { kUninitialised, kResetting, kRunning, kBackoff, kLost };
const char* to_string(Mpu6050State s);

struct Mpu6050Health {
  Mpu6050State state = Mpu6050State::kUninitialised;
  std::uint64_t samples = 0;              // delivered
  std::uint64_t fifo_overflows = 0;       // INT_STATUS overflow → FIFO reset
  std::uint64_t fifo_resyncs = 0;         // count not a whole number of frames → FIFO reset
  std::uint64_t bus_errors = 0;           // failed transfers (NACK or bus error)
  std::uint64_t readback_mismatches = 0;  // configuration register found changed
  std::uint64_t reinits = 0;              // full initialisations after the first
  std::uint64_t lost_events = 0;          // entries into the lost state
  int consecutive_failures = 0;
  std::uint8_t who_am_i = 0;  // last answer
  std::string last_error;     // set on failures only
};

class Mpu6050Driver final : public ImuSource {
 public:
  static constexpr std::size_t kMaxFramesPerRead = 32;

  /// Checks the options (throws std::invalid_argument naming the bad one).
  /// `clock` is the time base of the stamps (CLOCK_MONOTONIC on the rig, the emulators'
  /// virtual clock in tests); it is read after the FIFO count, as the upper bound of the
  /// newest sample's time.
  Mpu6050Driver(I2cBus& bus, const Clock& clock, Mpu6050Options options, std::shared_ptr<spdlog::logger> log = nullptr);

  /// Probes WHO_AM_I and starts the initialisation (DEVICE_RESET); poll() completes it
  /// after reset_wait_s. Returns false (state lost, retried by poll(); health().last_error
  /// says why) when the device does not answer or is not an accepted part.
  bool start();
  /// Does whatever is due now and writes new samples, oldest first, to out.
  /// `data_ready`: time of the latest INT edge seen before this call, if the line is wired.
  /// Returns the number of samples written; allocates only when it records an error.
  std::size_t poll(std::optional<double> data_ready, std::span<ImuSample> out);
  std::size_t read(std::optional<double> data_ready, std::span<ImuSample> out) override {
    return poll(data_ready, out);
  }

  [[nodiscard]] const Mpu6050Health& health() const { return health_; }
  [[nodiscard]] double sample_period() const { return clock_.period(); }
  [[nodiscard]] double nominal_period() const;
  [[nodiscard]] const Mpu6050Options& options() const { return opt_; }
  /// Full-scale sensitivities in SI (LSB per rad/s, LSB per m/s^2).
  [[nodiscard]] double gyro_lsb_per_rad_s() const;
  [[nodiscard]] double accel_lsb_per_m_s2() const;

 private:
  struct ConfigRegister {
    std::uint8_t reg;
    std::uint8_t value;
  };
  bool begin_reset();
  bool configure();
  std::size_t read_fifo(std::optional<double> data_ready, std::span<ImuSample> out);
  bool check_readback();
  bool fifo_reset();
  void on_failure(std::uint8_t reg, const char* what, const I2cResult& r);
  void enter_lost(const std::string& why);
  void reinitialise(const std::string& why);
  void note(const std::string& msg);
  I2cResult read_reg(std::uint8_t reg, std::span<std::uint8_t> out);
  I2cResult write_reg(std::uint8_t reg, std::uint8_t value);

  I2cBus& bus_;
  const Clock& time_;
  Mpu6050Options opt_;
  std::shared_ptr<spdlog::logger> log_;
  Mpu6050Health health_;
  SampleClock clock_;
  std::array<ConfigRegister, 8> config_{};
  std::size_t readback_next_ = 0;
  double readback_due_ = 0.0;
  double retry_at_ = 0.0;
  double reset_done_at_ = 0.0;
  double backoff_ = 0.0;
  double last_data_t_ = 0.0;  // when frames last came
  double last_stamp_ = 0.0;   // time of the last delivered sample
  bool fifo_reset_pending_ = false;
  bool init_pending_ = false;  // the back-off ends in a full initialisation
  bool started_once_ = false;
  bool continuity_broken_ = true;
  std::uint64_t sequence_ = 0;
  std::array<std::uint8_t, kMaxFramesPerRead * mpu6050::kFrameBytes> buffer_{};
};

}  // namespace twinspin::hw
