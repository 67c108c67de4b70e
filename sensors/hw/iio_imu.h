// The optional second IMU source: the kernel's inv_mpu6050 IIO driver, which
// does the FIFO, the interrupt, overflow handling and per-sample time stamps itself.
// Configured through sysfs (/sys/bus/iio/devices/iio:deviceN: scan elements, buffer
// length, sampling_frequency, current_timestamp_clock = monotonic — the default is
// realtime), read from the buffer (/dev/iio:deviceN) as records of the enabled channels
// in index order, each aligned to its storage size (Documentation/ABI/testing/sysfs-bus-iio).
// Delivers the same ImuSample as Mpu6050Driver. Tested against a fake sysfs tree and a
// fake buffer file; not run on a kernel here.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>

#include "sensors/hw/imu_sample.h"
#include "sensors/hw/imu_source.h"

namespace twinspin::hw {

struct IioImuOptions {
  std::string name = "imu";
  std::string sysfs_dir = "/sys/bus/iio/devices/iio:device0";
  std::string buffer_path = "/dev/iio:device0";
  int sampling_frequency_hz = 100;  // the driver's 4..1000 Hz
  int buffer_length = 256;          // records the kernel buffers
};

struct IioImuHealth {
  std::uint64_t samples = 0;
  std::uint64_t read_errors = 0;
  std::uint64_t gaps = 0;  // time stamp steps over 1.5 periods (samples lost in the kernel)
};

class IioImu final : public ImuSource {
 public:
  static constexpr std::size_t kMaxRecord = 64;  // bytes

  explicit IioImu(IioImuOptions options);
  ~IioImu() override;
  IioImu(const IioImu&) = delete;
  IioImu& operator=(const IioImu&) = delete;

  /// Configures the device and its buffer and opens it; throws std::runtime_error naming
  /// the file that could not be read or written.
  void start();
  /// Disables the buffer and closes it.
  void stop();
  /// Reads the records available now (never blocks) into out, oldest first.
  std::size_t poll(std::span<ImuSample> out);
  std::size_t read(std::optional<double> /*data_ready*/, std::span<ImuSample> out) override { return poll(out); }

  [[nodiscard]] const IioImuHealth& health() const { return health_; }
  [[nodiscard]] std::size_t record_bytes() const { return record_bytes_; }

 private:
  struct Channel {  // one scan element
    bool enabled = false;
    std::size_t offset = 0;  // in the record
    int storage_bytes = 0;
    int bits = 0;
    int shift = 0;
    bool is_signed = true;
    bool big_endian = false;
  };
  enum Index { kAccX, kAccY, kAccZ, kGyroX, kGyroY, kGyroZ, kTemp, kTimestamp, kChannels };
  [[nodiscard]] double raw(const std::uint8_t* record, int ch) const;
  [[nodiscard]] std::int64_t timestamp(const std::uint8_t* record) const;

  IioImuOptions opt_;
  IioImuHealth health_;
  std::array<Channel, kChannels> ch_{};
  double acc_scale_ = 0.0, gyro_scale_ = 0.0, temp_scale_ = 0.0, temp_offset_ = 0.0;
  std::size_t record_bytes_ = 0;
  int fd_ = -1;
  std::array<std::uint8_t, 64 * kMaxRecord> buf_{};
  std::size_t buffered_ = 0;
  double last_t_ = 0.0;
  std::uint64_t sequence_ = 0;
};

}  // namespace twinspin::hw
