#include "daemon/rig_config.h"

#include <filesystem>
#include <numbers>

#include <fmt/format.h>

#include "config/hardware_config.h"
#include "fusion/units.h"
#include "sensors/hw/emulated_hw.h"

namespace twinspin::daemon {

using namespace config::yaml;

namespace {}

std::map<std::string, Handler> rig_keys(const std::string& file, RigConfig& r) {
  return {
      {"hardware", [&](auto& n, auto& k) { r.hardware_file = text(file, n, k); }},
      {"stall_retry_s", [&](auto& n, auto& k) { r.stall_retry_s = number(file, n, k, 0.0, 3600.0); }},
      {"realtime_priority",
       [&](auto& n, auto& k) { r.realtime_priority = static_cast<int>(integer(file, n, k, 0, 99)); }},
  };
}

std::map<std::string, Handler> emulated_keys(const std::string& file, EmulatedConfig& e) {
  return {
      {"table_start_deg",
       [&](auto& n, auto& k) {
         if (!n.IsSequence() || n.size() != 2) fail(file, n, k, "expected [table_a_deg, table_b_deg]");
         for (std::size_t i = 0; i < 2; ++i) e.table_start[i] = number(file, n[i], k, -360.0, 360.0) * kDeg;
       }},
      {"faults",
       [&](auto& n, auto& k) {
         if (!n.IsSequence()) fail(file, n, k, "expected a list of {name, from_s, to_s}");
         for (std::size_t i = 0; i < n.size(); ++i) {
           ScheduledFault f;
           const std::string key = fmt::format("{}[{}]", k, i);
           const auto& names = hw::scheduled_faults();
           walk(file, n[i], key,
                {{"name",
                  [&](auto& v, auto& kk) {
                    f.name = choice(file, v, kk, std::vector<std::string>(names.begin(), names.end()));
                  }},
                 {"from_s", [&](auto& v, auto& kk) { f.from_s = number(file, v, kk, 0.0, 1e8); }},
                 {"to_s", [&](auto& v, auto& kk) { f.to_s = number(file, v, kk, 0.0, 1e8); }}});
           if (f.name.empty()) fail(file, n[i], key, "a fault needs a name");
           if (!(f.to_s > f.from_s))
             fail(file, n[i], key, fmt::format("to_s {} must be after from_s {}", f.to_s, f.from_s));
           e.faults.push_back(f);
         }
       }},
  };
}

void load_rig_hardware(RigConfig& r, const std::string& base_dir) {
  const std::filesystem::path p(r.hardware_file);
  r.hardware_file =
      (p.is_absolute() ? p : std::filesystem::path(base_dir.empty() ? "." : base_dir) / p).lexically_normal().string();
  r.hardware = config::load_hardware_config(r.hardware_file);
}

std::vector<std::string> describe(const RigConfig& r) {
  std::vector<std::string> out = {fmt::format("rig.hardware = {}", r.hardware_file),
                                  fmt::format("rig.stall_retry_s = {:.4g} s{}", r.stall_retry_s,
                                              r.stall_retry_s == 0.0 ? " (a stalled table stays stopped)" : ""),
                                  fmt::format("rig.realtime_priority = {}{}", r.realtime_priority,
                                              r.realtime_priority == 0 ? " (no SCHED_FIFO)" : " (SCHED_FIFO)")};
  for (const auto& line : config::describe(r.hardware)) out.push_back("rig.hardware." + line);
  return out;
}

std::vector<std::string> describe(const EmulatedConfig& e) {
  std::vector<std::string> out = {
      fmt::format("emulated.table_start_deg = [{:.4g}, {:.4g}] deg", e.table_start[0] / kDeg, e.table_start[1] / kDeg)};
  for (const auto& f : e.faults)
    out.push_back(fmt::format("emulated.faults: {} from {:.6g} s to {:.6g} s", f.name, f.from_s, f.to_s));
  return out;
}

}  // namespace twinspin::daemon
