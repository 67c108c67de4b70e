#include "config/hardware_config.h"

#include <map>
#include <numbers>

#include <fmt/format.h>

#include "fusion/units.h"

namespace twinspin::config {

namespace {

using yaml::boolean;
using yaml::choice;
using yaml::fail;
using yaml::Handler;
using yaml::integer;
using yaml::number;
using yaml::walk;

// Where each GPIO line was given, to refuse a line used twice.
struct LineUse {
  std::map<std::int64_t, std::string> used;
  void claim(const std::string& file, const YAML::Node& n, const std::string& key, std::int64_t line) {
    const auto [it, fresh] = used.emplace(line, key);
    if (!fresh) fail(file, n, key, fmt::format("GPIO line {} is already '{}'", line, it->second));
  }
};

std::map<std::string, Handler> imu_keys(const std::string& file, hw::ImuConfig& c, LineUse& lines) {
  hw::Mpu6050Options& d = c.driver;
  auto u8 = [&](const YAML::Node& n, const std::string& k, int lo, int hi) {
    return static_cast<std::uint8_t>(integer(file, n, k, lo, hi));
  };
  return {
      {"address", [&, u8](auto& n, auto& k) { d.address = u8(n, k, 0x03, 0x77); }},
      {"accepted_who_am_i",
       [&, u8](auto& n, auto& k) {
         if (!n.IsSequence() || n.size() == 0) fail(file, n, k, "expected a non-empty list of ids (0x68, ...)");
         d.accepted_who_am_i.clear();
         for (const auto& id : n) d.accepted_who_am_i.push_back(u8(id, k, 0, 255));
       }},
      {"int_line",
       [&](auto& n, auto& k) {
         c.int_line = static_cast<int>(integer(file, n, k, -1, 1023));
         if (c.int_line >= 0) lines.claim(file, n, k, c.int_line);
       }},
      {"axes",
       [&](auto& n, auto& k) {
         const auto w = yaml::words(file, n, k, 3);
         std::string why;
         const auto r = hw::AxisRemap::parse({w[0], w[1], w[2]}, &why);
         if (!r) fail(file, n, k, why);
         c.mounting = *r;
       }},
      {"dlpf_cfg", [&](auto& n, auto& k) { d.dlpf_cfg = static_cast<int>(integer(file, n, k, 0, 6)); }},
      {"sample_rate_div", [&](auto& n, auto& k) { d.sample_rate_div = static_cast<int>(integer(file, n, k, 0, 255)); }},
      {"gyro_range_dps",
       [&](auto& n, auto& k) {
         d.gyro_range_dps = std::stoi(choice(file, n, k, {"250", "500", "1000", "2000"}));
       }},
      {"accel_range_g",
       [&](auto& n, auto& k) {
         d.accel_range_g = std::stoi(choice(file, n, k, {"2", "4", "8", "16"}));
       }},
      {"max_frames_per_read",
       [&](auto& n, auto& k) {
         d.max_frames_per_read = static_cast<int>(integer(file, n, k, 1, hw::Mpu6050Driver::kMaxFramesPerRead));
       }},
      {"readback_interval_s", [&](auto& n, auto& k) { d.readback_interval_s = number(file, n, k, 0.001, 60.0); }},
      {"max_consecutive_failures",
       [&](auto& n, auto& k) { d.max_consecutive_failures = static_cast<int>(integer(file, n, k, 1, 1000)); }},
      {"reinit_interval_s", [&](auto& n, auto& k) { d.reinit_interval_s = number(file, n, k, 0.01, 600.0); }},
  };
}

std::map<std::string, Handler> encoder_keys(const std::string& file, hw::EncoderConfig& c, LineUse& lines) {
  auto line = [&](unsigned& out) {
    return [&](const YAML::Node& n, const std::string& k) {
      out = static_cast<unsigned>(integer(file, n, k, 0, 1023));
      lines.claim(file, n, k, out);
    };
  };
  return {
      {"line_a", line(c.line_a)},
      {"line_b", line(c.line_b)},
      {"line_index", line(c.line_index)},
      {"counts_per_rev",
       [&](auto& n, auto& k) { c.decoder.counts_per_rev = static_cast<int>(integer(file, n, k, 4, 100000000)); }},
      {"index_tolerance_counts",
       [&](auto& n, auto& k) { c.decoder.index_tolerance_counts = static_cast<int>(integer(file, n, k, 0, 1000)); }},
      {"resync_on_index", [&](auto& n, auto& k) { c.decoder.resync_on_index = boolean(file, n, k); }},
      {"invert", [&](auto& n, auto& k) { c.decoder.invert = boolean(file, n, k); }},
  };
}

std::map<std::string, Handler> table_keys(const std::string& file, hw::TableConfig& c, LineUse& lines) {
  motor::TableControllerOptions& o = c.controller;
  auto line = [&](unsigned& out) {
    return [&](const YAML::Node& n, const std::string& k) {
      out = static_cast<unsigned>(integer(file, n, k, 0, 1023));
      lines.claim(file, n, k, out);
    };
  };
  return {
      {"step_line", line(c.lines.step)},
      {"dir_line", line(c.lines.dir)},
      {"enable_line", line(c.lines.enable)},
      {"enable_active_low", [&](auto& n, auto& k) { c.lines.enable_active_low = boolean(file, n, k); }},
      {"dir_inverted", [&](auto& n, auto& k) { c.lines.dir_inverted = boolean(file, n, k); }},
      {"steps_per_rev", [&](auto& n, auto& k) { o.steps_per_rev = number(file, n, k, 1.0, 1e7); }},
      {"reverse", [&](auto& n, auto& k) { o.reverse = boolean(file, n, k); }},
      {"min_pulse_us", [&](auto& n, auto& k) { c.timing.min_pulse_s = number(file, n, k, 0.1, 1000.0) * 1e-6; }},
      {"dir_setup_us", [&](auto& n, auto& k) { c.timing.dir_setup_s = number(file, n, k, 0.0, 1000.0) * 1e-6; }},
      {"enable_settle_ms",
       [&](auto& n, auto& k) { c.timing.enable_settle_s = number(file, n, k, 0.0, 1000.0) * 1e-3; }},
      {"max_step_rate_hz", [&](auto& n, auto& k) { c.timing.max_rate_steps_s = number(file, n, k, 1.0, 200000.0); }},
      {"max_rate_dps", [&](auto& n, auto& k) { o.limits.max_rate_rad_s = number(file, n, k, 0.01, 3600.0) * kDeg; }},
      {"max_accel_dps2",
       [&](auto& n, auto& k) { o.limits.max_accel_rad_s2 = number(file, n, k, 0.01, 36000.0) * kDeg; }},
      {"profile_gain_per_s", [&](auto& n, auto& k) { o.limits.gain_per_s = number(file, n, k, 0.0, 100.0); }},
      {"correction_gain_per_s", [&](auto& n, auto& k) { o.correction_gain_per_s = number(file, n, k, 0.0, 100.0); }},
      {"correction_deadband_deg",
       [&](auto& n, auto& k) { o.correction_deadband_rad = number(file, n, k, 0.0, 10.0) * kDeg; }},
      {"max_correction_dps", [&](auto& n, auto& k) { o.max_correction_rad_s = number(file, n, k, 0.0, 360.0) * kDeg; }},
      {"stall_threshold_deg",
       [&](auto& n, auto& k) { o.stall_threshold_rad = number(file, n, k, 0.01, 360.0) * kDeg; }},
      {"stall_time_s", [&](auto& n, auto& k) { o.stall_time_s = number(file, n, k, 0.0, 60.0); }},
      {"homing_rate_dps", [&](auto& n, auto& k) { o.homing_rate_rad_s = number(file, n, k, -360.0, 360.0) * kDeg; }},
      {"homing_timeout_s", [&](auto& n, auto& k) { o.homing_timeout_s = number(file, n, k, 0.1, 3600.0); }},
  };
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
  const auto imu_a = imu_keys(file, c.imu_a, lines), imu_b = imu_keys(file, c.imu_b, lines);
  const auto enc_a = encoder_keys(file, c.encoder_a, lines), enc_b = encoder_keys(file, c.encoder_b, lines);
  const auto tab_a = table_keys(file, c.table_a, lines), tab_b = table_keys(file, c.table_b, lines);
  walk(file, root, "",
       {{"i2c_bus", [&](auto& n, auto& k) { c.i2c_bus = yaml::text(file, n, k); }},
        {"gpio_chip", [&](auto& n, auto& k) { c.gpio_chip = yaml::text(file, n, k); }},
        {"step_rt_priority",
         [&](auto& n, auto& k) { c.step_rt_priority = static_cast<int>(integer(file, n, k, 1, 99)); }},
        {"imu_a", [&](auto& n, auto& k) { walk(file, n, k, imu_a); }},
        {"imu_b", [&](auto& n, auto& k) { walk(file, n, k, imu_b); }},
        {"encoder_a", [&](auto& n, auto& k) { walk(file, n, k, enc_a); }},
        {"encoder_b", [&](auto& n, auto& k) { walk(file, n, k, enc_b); }},
        {"table_a", [&](auto& n, auto& k) { walk(file, n, k, tab_a); }},
        {"table_b", [&](auto& n, auto& k) { walk(file, n, k, tab_b); }}});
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
  std::vector<std::string> out = {
      fmt::format("i2c_bus = {}", c.i2c_bus),
      fmt::format("gpio_chip = {}", c.gpio_chip),
      fmt::format("step_rt_priority = {}", c.step_rt_priority),
  };
  for (const auto* imu : {&c.imu_a, &c.imu_b}) {
    const auto& d = imu->driver;
    std::string ids;
    for (auto id : d.accepted_who_am_i) ids += fmt::format("{}0x{:02x}", ids.empty() ? "" : ", ", id);
    const auto w = imu->mounting.words();
    out.push_back(fmt::format("{}: address 0x{:02x}, accepted WHO_AM_I [{}], INT line {}, axes [{}, {}, {}]", d.name,
                              d.address, ids, imu->int_line, w[0], w[1], w[2]));
    out.push_back(fmt::format("{}: DLPF_CFG {}, SMPLRT_DIV {} ({:.1f} Hz), ±{} deg/s, ±{} g", d.name, d.dlpf_cfg,
                              d.sample_rate_div, 1.0 / hw::nominal_period_s(d), d.gyro_range_dps, d.accel_range_g));
  }
  for (const auto& [name, e] : {std::pair{"encoder_a", &c.encoder_a}, std::pair{"encoder_b", &c.encoder_b}}) {
    out.push_back(fmt::format("{}: lines A {} B {} index {}, {} counts/rev{}", name, e->line_a, e->line_b,
                              e->line_index, e->decoder.counts_per_rev, e->decoder.invert ? ", inverted" : ""));
  }
  for (const auto* t : {&c.table_a, &c.table_b}) {
    const auto& o = t->controller;
    out.push_back(fmt::format(
        "{}: lines STEP {} DIR {} ENABLE {}{}, {:.0f} steps/rev, pulse {:.1f} us, DIR set-up {:.1f} us", o.name,
        t->lines.step, t->lines.dir, t->lines.enable, t->lines.enable_active_low ? " (active low)" : "",
        o.steps_per_rev, t->timing.min_pulse_s * 1e6, t->timing.dir_setup_s * 1e6));
    out.push_back(fmt::format("{}: limits {:.1f} deg/s, {:.1f} deg/s^2; stall {:.2f} deg for {:.2f} s", o.name,
                              o.limits.max_rate_rad_s / kDeg, o.limits.max_accel_rad_s2 / kDeg,
                              o.stall_threshold_rad / kDeg, o.stall_time_s));
  }
  return out;
}

}  // namespace twinspin::config
