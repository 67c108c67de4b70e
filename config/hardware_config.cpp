#include "config/hardware_config.h"

#include <map>
#include <numbers>

#include <fmt/format.h>

#include "config/field_table.h"
#include "fusion/units.h"

namespace twinspin::config {

namespace {

using yaml::fail;
using yaml::integer;

// Where each GPIO line was given, to refuse a line used twice.
struct LineUse {
  std::map<std::int64_t, std::string> used;
  void claim(const std::string& file, const YAML::Node& n, const std::string& key, std::int64_t line) {
    const auto [it, fresh] = used.emplace(line, key);
    if (!fresh) fail(file, n, key, fmt::format("GPIO line {} is already '{}'", line, it->second));
  }
};

using O = hw::HardwareConfig;
namespace F = fields;

/// A GPIO line number claimed in `lines` (may be null for printing).
template <class Get>
Field<O> gpio_line(std::string key, Get get, LineUse* lines) {
  return {std::move(key),
          [=](const std::string& file, const YAML::Node& n, const std::string& k, O& o) {
            get(o) = static_cast<unsigned>(integer(file, n, k, 0, 1023));
            lines->claim(file, n, k, get(o));
          },
          [=](const O& o) { return fmt::format("{}", get(o)); }};
}

/// The keys of one IMU (imu_a, imu_b).
void imu_fields(std::vector<Field<O>>& t, const std::string& p, hw::ImuConfig O::*imu, LineUse* lines) {
#define TS_IMU(member) \
  [imu](auto& o) -> auto& { return (o.*imu).member; }
  t.push_back({p + ".address",
               [=](const std::string& file, const YAML::Node& n, const std::string& k, O& o) {
                 (o.*imu).driver.address = static_cast<std::uint8_t>(integer(file, n, k, 0x03, 0x77));
               },
               [=](const O& o) { return fmt::format("0x{:02x}", (o.*imu).driver.address); }});
  t.push_back({p + ".accepted_who_am_i",
               [=](const std::string& file, const YAML::Node& n, const std::string& k, O& o) {
                 if (!n.IsSequence() || n.size() == 0) fail(file, n, k, "expected a non-empty list of ids (0x68, ...)");
                 auto& ids = (o.*imu).driver.accepted_who_am_i;
                 ids.clear();
                 for (const auto& id : n) ids.push_back(static_cast<std::uint8_t>(integer(file, id, k, 0, 255)));
               },
               [=](const O& o) {
                 std::string ids;
                 for (auto id : (o.*imu).driver.accepted_who_am_i)
                   ids += fmt::format("{}0x{:02x}", ids.empty() ? "" : ", ", id);
                 return "[" + ids + "]";
               }});
  t.push_back({p + ".int_line",
               [=](const std::string& file, const YAML::Node& n, const std::string& k, O& o) {
                 int& line = (o.*imu).int_line;
                 line = static_cast<int>(integer(file, n, k, -1, 1023));
                 if (line >= 0) lines->claim(file, n, k, line);
               },
               [=](const O& o) { return fmt::format("{}", (o.*imu).int_line); }});
  t.push_back({p + ".axes",
               [=](const std::string& file, const YAML::Node& n, const std::string& k, O& o) {
                 const auto w = yaml::words(file, n, k, 3);
                 std::string why;
                 const auto r = hw::AxisRemap::parse({w[0], w[1], w[2]}, &why);
                 if (!r) fail(file, n, k, why);
                 (o.*imu).mounting = *r;
               },
               [=](const O& o) {
                 const auto w = (o.*imu).mounting.words();
                 return fmt::format("[{}, {}, {}]", w[0], w[1], w[2]);
               }});
  t.push_back(F::integer<O>(p + ".dlpf_cfg", TS_IMU(driver.dlpf_cfg), 0, 6));
  t.push_back(F::integer<O>(p + ".sample_rate_div", TS_IMU(driver.sample_rate_div), 0, 255));
  const auto range = [](std::initializer_list<int> values) {
    std::vector<std::pair<std::string, int>> names;
    for (int v : values) names.emplace_back(std::to_string(v), v);
    return names;
  };
  t.push_back(F::choice<O>(p + ".gyro_range_dps", TS_IMU(driver.gyro_range_dps), range({250, 500, 1000, 2000})));
  t.back().show = [imu](const O& o) { return fmt::format("±{} deg/s", (o.*imu).driver.gyro_range_dps); };
  t.push_back(F::choice<O>(p + ".accel_range_g", TS_IMU(driver.accel_range_g), range({2, 4, 8, 16})));
  t.back().show = [imu](const O& o) { return fmt::format("±{} g", (o.*imu).driver.accel_range_g); };
  t.push_back(F::integer<O>(p + ".max_frames_per_read", TS_IMU(driver.max_frames_per_read), 1,
                            hw::Mpu6050Driver::kMaxFramesPerRead));
  t.push_back(F::number<O>(p + ".readback_interval_s", TS_IMU(driver.readback_interval_s), 0.001, 60.0, 1.0, "s"));
  t.push_back(F::integer<O>(p + ".max_consecutive_failures", TS_IMU(driver.max_consecutive_failures), 1, 1000));
  t.push_back(F::number<O>(p + ".reinit_interval_s", TS_IMU(driver.reinit_interval_s), 0.01, 600.0, 1.0, "s"));
#undef TS_IMU
}

/// The keys of one encoder (encoder_a, encoder_b).
void encoder_fields(std::vector<Field<O>>& t, const std::string& p, hw::EncoderConfig O::*enc, LineUse* lines) {
#define TS_ENC(member) \
  [enc](auto& o) -> auto& { return (o.*enc).member; }
  t.push_back(gpio_line(p + ".line_a", TS_ENC(line_a), lines));
  t.push_back(gpio_line(p + ".line_b", TS_ENC(line_b), lines));
  t.push_back(gpio_line(p + ".line_index", TS_ENC(line_index), lines));
  t.push_back(F::integer<O>(p + ".counts_per_rev", TS_ENC(decoder.counts_per_rev), 4, 100000000));
  t.push_back(F::integer<O>(p + ".index_tolerance_counts", TS_ENC(decoder.index_tolerance_counts), 0, 1000));
  t.push_back(F::boolean<O>(p + ".resync_on_index", TS_ENC(decoder.resync_on_index)));
  t.push_back(F::boolean<O>(p + ".invert", TS_ENC(decoder.invert)));
#undef TS_ENC
}

/// The keys of one turntable (table_a, table_b).
void table_fields(std::vector<Field<O>>& t, const std::string& p, hw::TableConfig O::*tab, LineUse* lines) {
#define TS_TAB(member) \
  [tab](auto& o) -> auto& { return (o.*tab).member; }
  t.push_back(gpio_line(p + ".step_line", TS_TAB(lines.step), lines));
  t.push_back(gpio_line(p + ".dir_line", TS_TAB(lines.dir), lines));
  t.push_back(gpio_line(p + ".enable_line", TS_TAB(lines.enable), lines));
  t.push_back(F::boolean<O>(p + ".enable_active_low", TS_TAB(lines.enable_active_low)));
  t.push_back(F::boolean<O>(p + ".dir_inverted", TS_TAB(lines.dir_inverted)));
  t.push_back(F::number<O>(p + ".steps_per_rev", TS_TAB(controller.steps_per_rev), 1.0, 1e7));
  t.push_back(F::boolean<O>(p + ".reverse", TS_TAB(controller.reverse)));
  t.push_back(F::number<O>(p + ".min_pulse_us", TS_TAB(timing.min_pulse_s), 0.1, 1000.0, 1e-6, "us"));
  t.push_back(F::number<O>(p + ".dir_setup_us", TS_TAB(timing.dir_setup_s), 0.0, 1000.0, 1e-6, "us"));
  t.push_back(F::number<O>(p + ".enable_settle_ms", TS_TAB(timing.enable_settle_s), 0.0, 1000.0, 1e-3, "ms"));
  t.push_back(
      F::number<O>(p + ".max_step_rate_hz", TS_TAB(timing.max_rate_steps_s), 1.0, 200000.0, 1.0, "Hz", "{:.6g}"));
  t.push_back(F::number<O>(p + ".max_rate_dps", TS_TAB(controller.limits.max_rate_rad_s), 0.01, 3600.0, kDeg, "deg/s"));
  t.push_back(
      F::number<O>(p + ".max_accel_dps2", TS_TAB(controller.limits.max_accel_rad_s2), 0.01, 36000.0, kDeg, "deg/s^2"));
  t.push_back(F::number<O>(p + ".profile_gain_per_s", TS_TAB(controller.limits.gain_per_s), 0.0, 100.0, 1.0, "1/s"));
  t.push_back(
      F::number<O>(p + ".correction_gain_per_s", TS_TAB(controller.correction_gain_per_s), 0.0, 100.0, 1.0, "1/s"));
  t.push_back(
      F::number<O>(p + ".correction_deadband_deg", TS_TAB(controller.correction_deadband_rad), 0.0, 10.0, kDeg, "deg"));
  t.push_back(
      F::number<O>(p + ".max_correction_dps", TS_TAB(controller.max_correction_rad_s), 0.0, 360.0, kDeg, "deg/s"));
  t.push_back(
      F::number<O>(p + ".stall_threshold_deg", TS_TAB(controller.stall_threshold_rad), 0.01, 360.0, kDeg, "deg"));
  t.push_back(F::number<O>(p + ".stall_time_s", TS_TAB(controller.stall_time_s), 0.0, 60.0, 1.0, "s"));
  t.push_back(F::number<O>(p + ".homing_rate_dps", TS_TAB(controller.homing_rate_rad_s), -360.0, 360.0, kDeg, "deg/s"));
  t.push_back(F::number<O>(p + ".homing_timeout_s", TS_TAB(controller.homing_timeout_s), 0.1, 3600.0, 1.0, "s"));
#undef TS_TAB
}

/// Every key of the hardware file once; `lines` (claims of GPIO lines, only used by the
/// readers) may be null for printing.
std::vector<Field<O>> hardware_fields(LineUse* lines) {
  std::vector<Field<O>> t = {
      F::text<O>(
          "i2c_bus", [](auto& o) -> auto& { return o.i2c_bus; }),
      F::text<O>(
          "gpio_chip", [](auto& o) -> auto& { return o.gpio_chip; }),
      F::integer<O>(
          "step_rt_priority", [](auto& o) -> auto& { return o.step_rt_priority; }, 1, 99),
  };
  imu_fields(t, "imu_a", &O::imu_a, lines);
  imu_fields(t, "imu_b", &O::imu_b, lines);
  encoder_fields(t, "encoder_a", &O::encoder_a, lines);
  encoder_fields(t, "encoder_b", &O::encoder_b, lines);
  table_fields(t, "table_a", &O::table_a, lines);
  table_fields(t, "table_b", &O::table_b, lines);
  return t;
}

}  // namespace

hw::HardwareConfig parse_hardware_config(const std::string& yaml_text, const std::string& file,
                                         hw::HardwareConfig base) {
  const YAML::Node root = yaml::parse(yaml_text, file);
  if (root.IsNull()) return base;
  // Lines are claimed as they are read; the defaults of sections the file leaves out are
  // not checked against each other (they are the reference rig's, distinct).
  LineUse lines;
  hw::HardwareConfig& c = base;
  walk_fields(file, root, "", hardware_fields(&lines), c);
  if (c.imu_a.driver.address == c.imu_b.driver.address) {  // name the address the file gives
    const bool in_b = root["imu_b"] && root["imu_b"]["address"];
    const char* key = in_b ? "imu_b" : "imu_a";
    fail(file, root[key] && root[key]["address"] ? root[key]["address"] : root, std::string(key) + ".address",
         fmt::format("0x{:02x} is {}'s address too", c.imu_a.driver.address, in_b ? "imu_a" : "imu_b"));
  }
  c.table_a.lines.chip = c.gpio_chip;
  c.table_b.lines.chip = c.gpio_chip;
  return base;
}

hw::HardwareConfig load_hardware_config(const std::string& path, const hw::HardwareConfig& base) {
  return parse_hardware_config(yaml::read_file(path), path, base);
}

std::vector<std::string> describe(const hw::HardwareConfig& c) {
  std::vector<std::string> out = describe_fields(hardware_fields(nullptr), c);
  // What the registers give (MPU6050 register map §4.2).
  for (const auto* imu : {&c.imu_a, &c.imu_b})
    out.push_back(fmt::format("{}: output rate {:.1f} Hz", imu->driver.name, 1.0 / hw::nominal_period_s(imu->driver)));
  return out;
}

}  // namespace twinspin::config
