// config/hardware.yaml and its loader: the shipped file loads with the documented values;
// every kind of mistake is refused with file, line and key; axis remaps are the 24 proper
// rotations, checked against rotations built independently.
#include <cmath>
#include <numbers>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "config/hardware_config.h"
#include "fusion/units.h"
#include "tests/support/config_error.h"

namespace twinspin::config {
namespace {

std::string error_of(const std::string& yaml) {
  return testing::config_error_of([&] { return parse_hardware_config(yaml, "hw.yaml"); });
}

TEST(HardwareConfig, TheShippedFileLoadsWithItsValuesInSi) {
  const hw::HardwareConfig c = load_hardware_config(std::string(TWINSPIN_SOURCE_DIR) + "/config/hardware.yaml");
  EXPECT_EQ(c.i2c_bus, "/dev/i2c-1");
  EXPECT_EQ(c.imu_a.driver.address, 0x68);
  EXPECT_EQ(c.imu_b.driver.address, 0x69);
  EXPECT_EQ(c.imu_a.driver.accepted_who_am_i, (std::vector<std::uint8_t>{0x68, 0x70, 0x98}));
  EXPECT_EQ(c.imu_a.int_line, 17);
  EXPECT_EQ(c.imu_a.driver.dlpf_cfg, 3);
  EXPECT_EQ(c.imu_a.driver.sample_rate_div, 9);
  EXPECT_EQ(c.encoder_b.line_index, 12u);
  EXPECT_EQ(c.encoder_a.decoder.counts_per_rev, 10000);
  EXPECT_EQ(c.table_a.lines.step, 20u);
  EXPECT_EQ(c.table_a.lines.chip, "gpiochip0");
  EXPECT_NEAR(c.table_a.timing.min_pulse_s, 7.5e-6, 1e-15);
  EXPECT_NEAR(c.table_a.controller.law.amplitude, 90.0 * kDeg, 1e-12);
  EXPECT_NEAR(c.table_a.controller.limits.max_rate_rad_s, 60.0 * kDeg, 1e-12);
  EXPECT_NEAR(c.table_b.controller.stall_threshold_rad, 2.0 * kDeg, 1e-12);
  EXPECT_FALSE(describe(c).empty());
}

TEST(HardwareConfig, MistakesNameFileLineAndKey) {
  EXPECT_EQ(error_of("imu_a:\n  adress: 0x68\n"), "hw.yaml:2: key 'imu_a.adress': unknown key");
  // The tables' law is the daemon configuration's (tables:), not the wiring's.
  EXPECT_EQ(error_of("table_a:\n  law: sine\n"), "hw.yaml:2: key 'table_a.law': unknown key");
  EXPECT_EQ(error_of("imu_a:\n  dlpf_cfg: 7\n"), "hw.yaml:2: key 'imu_a.dlpf_cfg': 7 is out of range [0, 6]");
  EXPECT_EQ(error_of("imu_b:\n  dlpf_cfg: fast\n"), "hw.yaml:2: key 'imu_b.dlpf_cfg': not a whole number: 'fast'");
  EXPECT_EQ(error_of("imu_a:\n  gyro_range_dps: 300\n"),
            "hw.yaml:2: key 'imu_a.gyro_range_dps': '300' is not one of: 250, 500, 1000, 2000");
  EXPECT_EQ(error_of("table_a:\n  min_pulse_us: [1, 2]\n"), "hw.yaml:2: key 'table_a.min_pulse_us': expected a number");
  EXPECT_EQ(error_of("table_b:\n  reverse: maybe\n"),
            "hw.yaml:2: key 'table_b.reverse': expected true or false, got 'maybe'");
  EXPECT_EQ(error_of("imu_a:\n  address: 0x69\n"), "hw.yaml:2: key 'imu_a.address': 0x69 is imu_b's address too");
  EXPECT_EQ(error_of("encoder_a:\n  line_a: 5\n  line_b: 5\n"),
            "hw.yaml:3: key 'encoder_a.line_b': GPIO line 5 is already 'encoder_a.line_a'");
  EXPECT_EQ(error_of("imu_a:\n  axes: [x, x, z]\n"), "hw.yaml:2: key 'imu_a.axes': chip axis x is named twice");
  EXPECT_EQ(error_of("imu_a:\n  axes: [x, y, -z]\n"),
            "hw.yaml:2: key 'imu_a.axes': the axes form a mirror image (determinant -1), not a mounting");
  EXPECT_EQ(error_of("imu_a:\n  axes: [x, y]\n"), "hw.yaml:2: key 'imu_a.axes': expected a list of 3 items");
  EXPECT_EQ(error_of("imu_a: [1\n"), "hw.yaml:2: end of sequence flow not found");
  EXPECT_EQ(error_of("i2c_bus: /dev/i2c-3\nimu_a:\n  address: 012\n"),
            "hw.yaml:3: key 'imu_a.address': not a whole number: '012'");
}

TEST(HardwareConfig, HexAndDecimalNumbersAndPartialFilesOverTheDefaults) {
  const hw::HardwareConfig c =
      parse_hardware_config("imu_b:\n  address: 104\n  int_line: -1\nimu_a:\n  address: 0x69\n", "x");
  EXPECT_EQ(c.imu_b.driver.address, 104);
  EXPECT_EQ(c.imu_a.driver.address, 0x69);
  EXPECT_EQ(c.imu_b.int_line, -1);
  EXPECT_EQ(c.imu_a.driver.dlpf_cfg, hw::Mpu6050Options{}.dlpf_cfg);  // untouched
}

// The 24 mountings: every signed permutation with determinant +1 parses, maps the chip
// axes as written, and equals a rotation built from R_x/R_y/R_z (fusion/frames.h) by
// quarter turns — an independent construction of the same group.
TEST(AxisRemap, TheTwentyFourProperRotations) {
  const char* axes[] = {"x", "y", "z", "-x", "-y", "-z"};
  std::set<std::string> proper;
  for (const char* a : axes) {
    for (const char* b : axes) {
      for (const char* c : axes) {
        std::string why;
        const auto r = hw::AxisRemap::parse({a, b, c}, &why);
        if (!r) continue;
        EXPECT_NEAR(r->matrix().determinant(), 1.0, 1e-12);
        EXPECT_TRUE((r->matrix() * r->matrix().transpose()).isIdentity(1e-12));
        const Vec3 chip(1.0, 2.0, 3.0);
        const Vec3 s = r->apply(chip);
        const std::string words[3] = {a, b, c};
        for (int i = 0; i < 3; ++i) {
          const double sign = words[i][0] == '-' ? -1.0 : 1.0;
          EXPECT_EQ(s[i], sign * chip[words[i].back() - 'x']);
        }
        EXPECT_EQ(r->words()[0], words[0]);
        proper.insert(std::string(a) + b + c);
      }
    }
  }
  EXPECT_EQ(proper.size(), 24u);
  // Every quarter-turn composition R_z^i R_y^j R_x^k is one of them, and all 24 appear.
  std::set<std::string> generated;
  const double q = std::numbers::pi / 2.0;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      for (int k = 0; k < 4; ++k) {
        const Mat3 R = R_z(i * q) * R_y(j * q) * R_x(k * q);
        std::string key;
        for (int row = 0; row < 3; ++row) {
          for (int col = 0; col < 3; ++col) {
            if (std::abs(R(row, col)) < 0.5) continue;
            key += std::string(R(row, col) < 0 ? "-" : "") + static_cast<char>('x' + col);
          }
        }
        EXPECT_EQ(proper.count(key), 1u) << key;
        generated.insert(key);
      }
    }
  }
  EXPECT_EQ(generated.size(), 24u);
}

}  // namespace
}  // namespace twinspin::config
