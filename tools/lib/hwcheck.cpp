#include "tools/lib/hwcheck.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "fusion/units.h"
#include "sensors/hw/mpu6050_driver.h"
#include "sensors/hw/quadrature_decoder.h"

namespace twinspin::tools {

namespace {

struct ImuRun {
  std::size_t samples = 0;
  Vec3 gyro_sum = Vec3::Zero();
  Vec3 acc_sum = Vec3::Zero();
  double temp_sum = 0.0;
  double t_first = 0.0, t_last = 0.0;
};

void check_imus(hw::HwBackend& hw, const hw::HardwareConfig& config, const HwCheckOptions& o,
                std::vector<CheckItem>& items) {
  std::array<const hw::ImuConfig*, 2> cfg = {&config.imu_a, &config.imu_b};
  std::array<std::unique_ptr<hw::Mpu6050Driver>, 2> drv;
  std::array<bool, 2> probed{};
  for (int i = 0; i < 2; ++i) {
    drv[i] = std::make_unique<hw::Mpu6050Driver>(hw.i2c(), hw.clock(), cfg[i]->driver);
    probed[i] = drv[i]->start();
    const auto& h = drv[i]->health();
    items.push_back({cfg[i]->driver.name + ".probe", probed[i],
                     probed[i] ? fmt::format("{} address 0x{:02x}: WHO_AM_I 0x{:02x}", hw.i2c().name(),
                                             cfg[i]->driver.address, h.who_am_i)
                               : h.last_error});
  }
  // Let the resets finish, then read for imu_seconds.
  std::array<ImuRun, 2> run{};
  std::array<hw::ImuSample, 32> buf{};
  const double t_start = hw.clock().now();
  const double t_data = t_start + cfg[0]->driver.reset_wait_s + 0.05;
  const double t_end = t_data + o.imu_seconds;
  while (hw.clock().now() < t_end) {
    hw.wait(0.002);
    for (int i = 0; i < 2; ++i) {
      if (!probed[i]) continue;
      const std::size_t n = drv[i]->poll(hw.data_ready(i), buf);
      for (std::size_t k = 0; k < n; ++k) {
        if (buf[k].t < t_data) continue;
        ImuRun& r = run[i];
        if (r.samples == 0) r.t_first = buf[k].t;
        r.t_last = buf[k].t;
        ++r.samples;
        r.gyro_sum += buf[k].gyro;
        r.acc_sum += buf[k].acc;
        r.temp_sum += buf[k].temp_c;
      }
    }
  }
  for (int i = 0; i < 2; ++i) {
    const std::string name = cfg[i]->driver.name + ".data";
    if (!probed[i]) {
      items.push_back({name, false, "not read: the probe failed"});
      continue;
    }
    const ImuRun& r = run[i];
    const auto& h = drv[i]->health();
    if (r.samples < 2) {
      items.push_back({name, false,
                       fmt::format("{} samples in {:.2f} s ({}); {}", r.samples, o.imu_seconds, hw::to_string(h.state),
                                   h.last_error)});
      continue;
    }
    const auto n = static_cast<double>(r.samples);
    const double rate = (n - 1.0) / (r.t_last - r.t_first);
    const double nominal = 1.0 / drv[i]->nominal_period();
    const double acc = (r.acc_sum / n).norm();
    const double gyro_dps = (r.gyro_sum / n).norm() / kDeg;
    const bool rate_ok = std::abs(rate / nominal - 1.0) <= o.rate_tolerance;
    const bool acc_ok = std::abs(acc / kStandardGravity - 1.0) <= o.gravity_tolerance;
    const bool gyro_ok = gyro_dps <= o.max_gyro_offset_dps;
    const bool health_ok = h.fifo_overflows == 0 && h.state == hw::Mpu6050State::kRunning;
    items.push_back(
        {name, rate_ok && acc_ok && gyro_ok && health_ok,
         fmt::format("{} samples at {:.2f} Hz (nominal {:.2f}{}), |acc| {:.3f} m/s^2{}, |gyro| {:.3f} deg/s{}, "
                     "{:.1f} degC, {} bus errors, {} FIFO overflows, {}",
                     r.samples, rate, nominal, rate_ok ? "" : ": off", acc, acc_ok ? "" : " (not 1 g: not still?)",
                     gyro_dps, gyro_ok ? "" : " (beyond the offset limit)", r.temp_sum / n, h.bus_errors,
                     h.fifo_overflows, hw::to_string(h.state))});
  }
}

void drain(hw::EdgeEventSource& src, hw::QuadratureDecoder& dec) {
  std::array<hw::EdgeEvent, 64> ev{};
  for (std::size_t n = 0; (n = src.read(ev, std::chrono::nanoseconds(0))) > 0;) {
    for (std::size_t i = 0; i < n; ++i) dec.on_event(ev[i]);
  }
}

void check_table(hw::HwBackend& hw, int i, const hw::TableConfig& t, const hw::EncoderConfig& e,
                 const HwCheckOptions& o, std::vector<CheckItem>& items) {
  const std::string name = t.controller.name;
  hw::QuadratureOptions qo = e.decoder;
  qo.zero_at_index = false;  // counts from the start of the revolution
  qo.resync_on_index = false;
  hw::QuadratureDecoder dec(qo);
  hw::EdgeEventSource& src = hw.encoder(i);
  motor::StepGenerator& gen = hw.stepper(i);
  drain(src, dec);  // whatever came before the check
  dec.start(src.levels());
  const std::uint64_t index_before = dec.health().index_pulses;
  const std::int64_t count0 = dec.count();

  const auto steps_target = static_cast<std::int64_t>(std::llround(t.controller.steps_per_rev));
  const std::int64_t pos0 = gen.position();
  gen.enable(true);
  gen.set_rate(static_cast<double>(steps_target) / o.revolution_seconds);
  const double t0 = hw.clock().now();
  while (std::abs(gen.position() - pos0) < steps_target && hw.clock().now() - t0 < 2.0 * o.revolution_seconds + 1.0) {
    hw.wait(0.002);
    drain(src, dec);
  }
  gen.set_rate(0.0);
  hw.wait(0.2);  // settle
  drain(src, dec);
  dec.on_levels(src.levels());
  gen.enable(false);

  const std::int64_t steps = gen.position() - pos0;
  const double expected =
      static_cast<double>(steps) * qo.counts_per_rev / t.controller.steps_per_rev * (t.controller.reverse ? -1.0 : 1.0);
  const auto counts = static_cast<double>(dec.count() - count0);
  const double apart = counts - expected;
  const auto& h = dec.health();
  const bool steps_ok = steps == steps_target;
  const bool enc_ok = std::abs(apart) <= o.encoder_tolerance_counts && h.illegal_transitions == 0;
  items.push_back({name + ".encoder_vs_steps", steps_ok && enc_ok,
                   fmt::format("{} steps{} -> {:.0f} counts expected, {:.0f} decoded ({:+.0f}, tolerance {:.0f}); "
                               "{} illegal transitions, {} redundant edges",
                               steps, steps_ok ? "" : fmt::format(" of {} (timed out)", steps_target), expected, counts,
                               apart, o.encoder_tolerance_counts, h.illegal_transitions, h.redundant_edges)});
  const std::uint64_t pulses = h.index_pulses - index_before;
  const bool index_ok = pulses >= 1 && h.lost_count_events == 0;
  items.push_back({name + ".index", index_ok,
                   pulses == 0
                       ? std::string("no index pulse in a revolution: index line not wired or broken")
                       : fmt::format("{} index pulses, last index-to-index error {:+} counts, {} lost-count events",
                                     pulses, h.last_index_error, h.lost_count_events)});
}

std::string json_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      out += fmt::format("\\u{:04x}", static_cast<int>(c));
      continue;
    }
    out += c;
  }
  return out;
}

}  // namespace

std::vector<CheckItem> run_hwcheck(hw::HwBackend& hw, const hw::HardwareConfig& config, const HwCheckOptions& options) {
  std::vector<CheckItem> items;
  if (options.imus) check_imus(hw, config, options, items);
  if (options.tables) {
    check_table(hw, 0, config.table_a, config.encoder_a, options, items);
    check_table(hw, 1, config.table_b, config.encoder_b, options, items);
  }
  return items;
}

std::string format_check_table(const std::vector<CheckItem>& items) {
  std::string out;
  std::size_t width = 0;
  for (const auto& i : items) width = std::max(width, i.name.size());
  for (const auto& i : items) out += fmt::format("{:<{}}  {}  {}\n", i.name, width, i.pass ? "PASS" : "FAIL", i.detail);
  const auto failed = std::count_if(items.begin(), items.end(), [](const CheckItem& i) { return !i.pass; });
  out += failed == 0 ? fmt::format("all {} checks passed\n", items.size())
                     : fmt::format("{} of {} checks FAILED\n", failed, items.size());
  return out;
}

std::string format_check_json(const std::vector<CheckItem>& items, const std::string& backend) {
  bool all = true;
  std::string list;
  for (const auto& i : items) {
    all = all && i.pass;
    if (!list.empty()) list += ",\n";
    list += fmt::format(R"(    {{"name": "{}", "pass": {}, "detail": "{}"}})", json_escape(i.name), i.pass,
                        json_escape(i.detail));
  }
  return fmt::format("{{\n  \"backend\": \"{}\",\n  \"pass\": {},\n  \"items\": [\n{}\n  ]\n}}\n", backend, all, list);
}

}  // namespace twinspin::tools
