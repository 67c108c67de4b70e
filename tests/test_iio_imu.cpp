// The IIO source against a fake sysfs tree and a fake buffer file laid out like the
// inv_mpu6050 driver's: configuration written, record layout from the scan elements
// (big-endian s16 channels, a little-endian s64 time stamp aligned to 8 bytes), scaling,
// time stamps, partial records.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "fusion/units.h"
#include "sensors/hw/iio_imu.h"

namespace twinspin::hw {
namespace {

namespace fs = std::filesystem;

class IioImuTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("twinspin_iio_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "scan_elements");
    fs::create_directories(dir_ / "buffer");
    put("buffer/enable", "0");
    put("buffer/length", "0");
    put("current_timestamp_clock", "realtime");
    put("sampling_frequency", "50");
    put("in_accel_scale", "0.000598550");    // 9.80665 / 16384: +-2 g
    put("in_anglvel_scale", "0.001064225");  // 1 / 16.4 deg/s: +-2000 deg/s
    put("in_temp_scale", "2.941176");        // m degC per LSB: 1000 / 340
    put("in_temp_offset", "12420.2");        // 36.53 degC * 340
    // inv_mpu6050: accel 0-2, temp 3, anglvel 4-6, timestamp 7.
    const char* names[] = {"in_accel_x",   "in_accel_y",   "in_accel_z",   "in_temp",
                           "in_anglvel_x", "in_anglvel_y", "in_anglvel_z", "in_timestamp"};
    for (int i = 0; i < 8; ++i) {
      put(std::string("scan_elements/") + names[i] + "_en", "0");
      put(std::string("scan_elements/") + names[i] + "_index", std::to_string(i));
      put(std::string("scan_elements/") + names[i] + "_type", i == 7 ? "le:s64/64>>0" : "be:s16/16>>0");
    }
    buffer_ = (dir_ / "buffer.dev").string();
    std::ofstream(buffer_, std::ios::binary).flush();
  }
  void TearDown() override { fs::remove_all(dir_); }

  void put(const std::string& rel, const std::string& v) { std::ofstream(dir_ / rel) << v << '\n'; }
  std::string get(const std::string& rel) {
    std::ifstream f(dir_ / rel);
    std::string s;
    std::getline(f, s);
    return s;
  }
  // One record: accel, temp, gyro raw (big-endian), 2 pad bytes, the time stamp (ns, little-endian).
  static std::vector<std::uint8_t> record(std::array<std::int16_t, 7> raw, std::int64_t t_ns) {
    std::vector<std::uint8_t> r(24, 0);
    for (std::size_t i = 0; i < 7; ++i) {
      r[2 * i] = static_cast<std::uint8_t>(static_cast<std::uint16_t>(raw[i]) >> 8);
      r[2 * i + 1] = static_cast<std::uint8_t>(static_cast<std::uint16_t>(raw[i]) & 0xFF);
    }
    for (std::size_t i = 0; i < 8; ++i) {
      r[16 + i] = static_cast<std::uint8_t>(static_cast<std::uint64_t>(t_ns) >> (8 * i));
    }
    return r;
  }
  void append(const std::vector<std::uint8_t>& bytes) {
    std::ofstream f(buffer_, std::ios::binary | std::ios::app);
    // NOLINTNEXTLINE(cppcoreguidelines-pro-type-reinterpret-cast): ostream writes bytes as char
    f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  }
  IioImuOptions options() const {
    IioImuOptions o;
    o.sysfs_dir = dir_.string();
    o.buffer_path = buffer_;
    o.sampling_frequency_hz = 200;
    return o;
  }
  fs::path dir_;
  std::string buffer_;
};

TEST_F(IioImuTest, ConfiguresTheDeviceThroughSysfs) {
  IioImu imu(options());
  imu.start();
  EXPECT_EQ(get("buffer/enable"), "1");
  EXPECT_EQ(get("buffer/length"), "256");
  EXPECT_EQ(get("sampling_frequency"), "200");
  EXPECT_EQ(get("current_timestamp_clock"), "monotonic") << "the default, realtime, jumps with the wall clock";
  EXPECT_EQ(get("scan_elements/in_anglvel_z_en"), "1");
  EXPECT_EQ(get("scan_elements/in_timestamp_en"), "1");
  EXPECT_EQ(imu.record_bytes(), 24u) << "7 x 2 bytes, the 8-byte time stamp aligned to 16";
  imu.stop();
  EXPECT_EQ(get("buffer/enable"), "0");
}

TEST_F(IioImuTest, ReadsScaledRecordsWithTheirTimeStampsAndKeepsPartialOnes) {
  IioImu imu(options());
  imu.start();
  // 1 g on z, 100 deg/s about x (1640 LSB at 16.4 LSB/(deg/s)), 25 degC.
  const std::array<std::int16_t, 7> raw = {
      0, -8192, 16384, static_cast<std::int16_t>(std::lround((25.0 - 36.53) * 340.0)), 1640, 0, -164};
  const std::int64_t t0 = 5'000'000'000LL;
  auto r0 = record(raw, t0), r1 = record(raw, t0 + 5'000'000), r2 = record(raw, t0 + 10'000'000);
  append(r0);
  append(std::vector<std::uint8_t>(r1.begin(), r1.begin() + 10));  // half a record so far
  std::array<ImuSample, 8> out{};
  ASSERT_EQ(imu.poll(out), 1u);
  const ImuSample& s = out[0];
  EXPECT_DOUBLE_EQ(s.t, 5.0);
  EXPECT_NEAR(s.acc.z(), kStandardGravity, 1e-4);
  EXPECT_NEAR(s.acc.y(), -9.80665 / 2.0, 1e-4);
  EXPECT_NEAR(s.gyro.x(), 100.0 * kDeg, 1e-5);
  EXPECT_NEAR(s.gyro.z(), -10.0 * kDeg, 1e-5);
  EXPECT_NEAR(s.temp_c, 25.0, 0.01);
  EXPECT_NEAR(s.dt, 0.005, 1e-12);
  append(std::vector<std::uint8_t>(r1.begin() + 10, r1.end()));
  append(r2);
  ASSERT_EQ(imu.poll(out), 2u);
  EXPECT_NEAR(out[0].t, 5.005, 1e-12);
  EXPECT_NEAR(out[1].t, 5.010, 1e-12);
  EXPECT_NEAR(out[1].dt, 0.005, 1e-12);
  EXPECT_EQ(out[1].sequence, 2u);
  // A gap in the kernel's time stamps is counted and the interval is not stretched over it.
  append(record(raw, t0 + 30'000'000));
  ASSERT_EQ(imu.poll(out), 1u);
  EXPECT_EQ(imu.health().gaps, 1u);
  EXPECT_NEAR(out[0].dt, 0.005, 1e-12);
  EXPECT_EQ(imu.health().samples, 4u);
}

TEST_F(IioImuTest, AMissingScanElementNamesTheFile) {
  fs::remove(dir_ / "scan_elements/in_anglvel_y_en");
  IioImu imu(options());
  try {
    imu.start();
    FAIL() << "started without in_anglvel_y";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("scan_elements/in_anglvel_y_en: missing"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace twinspin::hw
