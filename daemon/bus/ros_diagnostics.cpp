#include "daemon/bus/ros_diagnostics.h"

#include <algorithm>
#include <utility>

#include <fmt/format.h>

#include "daemon/bus/messages.h"
#include "daemon/bus/ros_imu.h"

namespace twinspin::bus {
namespace {

constexpr std::uint8_t kOk = diagnostic_msgs_msg_dds__DiagnosticStatus_Constants_OK;
constexpr std::uint8_t kWarn = diagnostic_msgs_msg_dds__DiagnosticStatus_Constants_WARN;
constexpr std::uint8_t kError = diagnostic_msgs_msg_dds__DiagnosticStatus_Constants_ERROR;

std::uint8_t device_level(std::uint8_t state) {
  switch (state) {
    case twinspin_bus_DEVICE_OK: return kOk;
    case twinspin_bus_DEVICE_LOST: return kError;
    default: return kWarn;  // degraded, stopped
  }
}

/// The C type has char*; dds_write only reads them.
char* chars(const std::string& s) { return const_cast<char*>(s.c_str()); }  // NOLINT(*-const-cast)

}  // namespace

void RosDiagnostics::Status::add(std::string key, std::string value) {
  if (n == kMaxValues) return;
  keys[n] = std::move(key);
  values[n] = std::move(value);
  ++n;
}

void RosDiagnostics::fill(const twinspin_bus_Health& h) {
  for (Status& s : parts_) s.n = 0;
  const auto imu = [](Status& s, const char* name, const twinspin_bus_ImuHealth& i) {
    s.name = fmt::format("twinspin: {}", name);
    s.level = device_level(i.state);
    s.message = std::string(device_text(i.state));
    s.add("samples", fmt::format("{}", i.samples));
    s.add("invalid", fmt::format("{}", i.invalid));
    s.add("fifo_overflows", fmt::format("{}", i.fifo_overflows));
    s.add("bus_errors", fmt::format("{}", i.bus_errors));
  };
  imu(parts_[0], "imu_a", h.imu_a);
  imu(parts_[1], "imu_b", h.imu_b);
  Status& enc = parts_[2];
  enc.name = "twinspin: encoders";
  enc.level = std::max(device_level(h.encoder_a.state), device_level(h.encoder_b.state));
  enc.message = fmt::format("a {}, b {}", device_text(h.encoder_a.state), device_text(h.encoder_b.state));
  enc.add("lost_counts_a", fmt::format("{}", h.encoder_a.lost_counts));
  enc.add("lost_counts_b", fmt::format("{}", h.encoder_b.lost_counts));
  Status& motor = parts_[3];
  motor.name = "twinspin: motor";
  motor.level = device_level(h.motor.state);
  motor.message = h.motor.failure != twinspin_bus_MOTOR_NO_FAILURE
                      ? fmt::format("{}: {}", device_text(h.motor.state), motor_failure_text(h.motor.failure))
                      : std::string(device_text(h.motor.state));
  motor.add("faults", fmt::format("{}", h.motor.faults));
  Status& filter = parts_[4];
  filter.name = "twinspin: filter";
  // Aligning is a state to wait for, not a fault; lost writes or samples are worth a look.
  filter.level = h.mode == twinspin_bus_MODE_ALIGNMENT || h.write_errors > 0 || h.sample_queue.drops > 0 ? kWarn : kOk;
  filter.message = fmt::format("mode {}", mode_text(h.mode));
  filter.add("filter_steps", fmt::format("{}", h.filter_steps));
  filter.add("mean_nis", fmt::format("{:.3f}", h.filter_nis));
  filter.add("sample_queue_drops", fmt::format("{}", h.sample_queue.drops));
  filter.add("write_errors", fmt::format("{}", h.write_errors));
  filter.add("cpu_load", fmt::format("{:.3f}", h.cpu_load));
  filter.add("uptime_s", fmt::format("{:.0f}", h.uptime_s));
  Status& gnss = parts_[5];
  gnss.name = "twinspin: gnss";
  gnss.level = h.gnss.requested && !h.gnss.aided ? kWarn : kOk;
  gnss.message = h.gnss.aided ? "aided" : h.gnss.requested ? "requested, not aided" : "not aided";
  gnss.add("received", fmt::format("{}", h.gnss.received));
  gnss.add("used", fmt::format("{}", h.gnss.used));
  gnss.add("rejected", fmt::format("{}", h.gnss.rejected_gate + h.gnss.rejected_accuracy));
}

const diagnostic_msgs_msg_dds__DiagnosticArray_& RosDiagnostics::from(const twinspin_bus_Health& h,
                                                                      std::int64_t unix_ns) {
  fill(h);
  for (std::size_t i = 0; i < kStatuses; ++i) {
    const Status& s = parts_[i];
    for (std::size_t k = 0; k < s.n; ++k) pairs_[i][k] = {chars(s.keys[k]), chars(s.values[k])};
    statuses_[i].level = s.level;
    statuses_[i].name = chars(s.name);
    statuses_[i].message = chars(s.message);
    statuses_[i].hardware_id = chars(hardware_id_);
    statuses_[i].values = {static_cast<std::uint32_t>(s.n), static_cast<std::uint32_t>(s.n), pairs_[i].data(), false};
  }
  msg_.header = ros_header(unix_ns, frame_id_);
  msg_.status = {kStatuses, kStatuses, statuses_.data(), false};
  return msg_;
}

}  // namespace twinspin::bus
