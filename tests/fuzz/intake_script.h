// The input of the daemon's intake targets: a short script, one event per line, each
// `event key=value ...` (a value runs to the next space; unknown keys are ignored; a
// missing key takes a good value, so a mutation changes one field of a sane message):
//
//   core aligning|aided     which prepared core the script runs on (first line; default aided)
//   sample n=1              the next n simulated samples (at most kMaxSamples in all)
//   fix stamp_ns= lat= lon= h= ve= vn= vu= sigma_p= sigma_v=
//                           a twinspin_bus_GnssFix as it comes from the bus (default: a good
//                           fix stamped with the newest sample's stamp); numbers by strtod
//                           and strtoll, so nan, inf, 1e999 and out-of-range integers occur
//   command id= client= name= has_heading= heading= duration_s= table_rate= sender= at_ns=
//                           a twinspin_bus_Command (client=- and name=- send null strings)
//                           from writer `sender` (default 1) received at at_ns (default: 1 ms
//                           after the previous command), through the daemon's whole command
//                           path (dispatch_command: intake, rate limit and repeats, core)
//
// The cores are made once per process (LLVMFuzzerInitialize): "aligning" after 5 s of a
// still simulated rig, "aided" after 25 s with 5 Hz fixes and mode.gnss_aided requested at
// 22 s; a bank of 2 filters (config/sim.yaml runs 16: the same code) without the reading
// smoother (its lag would hold a fix back 25 samples: now the next sample applies it), so
// that a run is a few filter steps at most. Every sample's
// stamp is its time in ns and the core's time scale 1, so bus fixes land on the samples' time.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "daemon/command_dispatch.h"
#include "daemon/config.h"
#include "daemon/embedded_config.h"
#include "daemon/fusion_core.h"
#include "daemon/sim_backend.h"

namespace twinspin::fuzz {

struct Event {
  std::string kind;
  std::map<std::string, std::string, std::less<>> fields;

  [[nodiscard]] const std::string* field(std::string_view key) const {
    const auto it = fields.find(key);
    return it == fields.end() ? nullptr : &it->second;
  }
  [[nodiscard]] double number(std::string_view key, double otherwise) const {
    const std::string* v = field(key);
    return v != nullptr ? std::strtod(v->c_str(), nullptr) : otherwise;
  }
  [[nodiscard]] std::int64_t integer(std::string_view key, std::int64_t otherwise) const {
    const std::string* v = field(key);
    return v != nullptr ? std::strtoll(v->c_str(), nullptr, 0) : otherwise;
  }
};

inline constexpr std::size_t kMaxEvents = 64;
inline constexpr std::size_t kMaxSamples = 3;  // per input

inline std::vector<Event> parse_script(std::string_view text) {
  std::vector<Event> events;
  while (!text.empty() && events.size() < kMaxEvents) {
    const std::size_t eol = text.find('\n');
    std::string_view line = text.substr(0, eol);
    text = eol == std::string_view::npos ? std::string_view() : text.substr(eol + 1);
    Event e;
    bool first = true;
    while (!line.empty()) {
      const std::size_t sp = line.find(' ');
      const std::string_view word = line.substr(0, sp);
      line = sp == std::string_view::npos ? std::string_view() : line.substr(sp + 1);
      if (word.empty()) continue;
      if (first) {
        e.kind = word;
        first = false;
        continue;
      }
      const std::size_t eq = word.find('=');
      if (eq == std::string_view::npos) {
        e.fields.emplace(std::string(word), "");
      } else {
        e.fields.emplace(std::string(word.substr(0, eq)), std::string(word.substr(eq + 1)));
      }
    }
    if (!e.kind.empty()) events.push_back(std::move(e));
  }
  return events;
}

struct NullOutputs final : daemon::Outputs {
  void attitude(const twinspin_bus_Attitude& /*a*/) override {}
  void estimates(const twinspin_bus_ErrorEstimates& /*e*/) override {}
  void sample(const twinspin_bus_SyncedSample& /*s*/) override {}
};

struct NullTables final : daemon::TableLaws {
  void constant_rate(double /*rate*/) override {}
  void modulate() override {}
};

/// A prepared core and the simulated samples that follow its last one.
struct PreparedCore {
  std::optional<daemon::FusionCore> core;
  std::vector<SyncedSample> next;
};

struct Cores {
  NullOutputs out;
  NullTables tables;
  daemon::DaemonConfig config;
  PreparedCore aligning, aided;

  Cores() : config(daemon::parse_daemon_config(daemon::kEmbeddedConfig, "embedded")) {
    config.sim.options.profile.kind = sim::ProfileKind::kStill;
    config.sim.options.profile.still_duration = 20.0;
    config.sim.options.duration = 40.0;
    config.sim.gnss.rate_hz = 5.0;
    config.sim.gnss.sigma_v = 0.1;
    config.estimator.bank.size = 2;
    config.estimator.smoothing_half_window = 0.0;
    config.sim.time_scale = 0.0;  // the virtual clock: the preparation does not wait 30 s of samples
    prepare(aligning, 5.0, false);
    prepare(aided, 25.0, true);
  }

  void prepare(PreparedCore& p, double until_s, bool request_gnss) {
    auto rig = std::make_shared<daemon::SimRig>(config.sim);
    daemon::SimSensors sensors(rig);
    p.core.emplace(config.estimator, config.publish, daemon::mode_options(config), daemon::calibration_options(config),
                   out, &tables);
    p.core->set_time_scale(1.0);
    SyncedSample s;
    std::int64_t stamp = 0;
    GnssFix fix;
    bool requested = false;
    while (sensors.read(s, stamp)) {
      if (s.t <= until_s) {
        p.core->on_sample(s, std::llround(s.t * 1e9));
        if (sensors.gnss(fix)) p.core->gnss(fix);
        if (request_gnss && !requested && s.t >= 22.0) {
          if (!p.core->command({"mode.gnss_aided"}).accepted) std::abort();  // the preparation is wrong
          requested = true;
        }
      } else if (p.next.size() < kMaxSamples) {
        p.next.push_back(s);
      } else {
        break;
      }
    }
    if (request_gnss && !p.core->gnss_requested()) std::abort();
  }
};

inline const Cores& cores() {
  static const Cores c;
  return c;
}

/// Runs the script's events of the kinds allowed (others are skipped) on a copy of a
/// prepared core. Every command goes through the daemon's command path (dispatch_command)
/// with a guard of the config's limits, as the fusion thread does.
inline void run_script(std::string_view text, bool fixes, bool commands) {
  const std::vector<Event> events = parse_script(text);
  const Cores& all = cores();
  const bool aligning = !events.empty() && events.front().kind == "core" && events.front().field("aligning");
  const PreparedCore& p = aligning ? all.aligning : all.aided;
  daemon::FusionCore core = *p.core;
  daemon::CommandGuard guard(all.config.commands);
  std::int64_t command_ns = 0;
  std::size_t next = 0;
  std::int64_t stamp_ns = std::llround(core.last_t() * 1e9);
  for (const Event& e : events) {
    if (e.kind == "sample") {
      const std::int64_t n = std::clamp<std::int64_t>(e.integer("n", 1), 0, kMaxSamples);
      for (std::int64_t i = 0; i < n && next < p.next.size(); ++i, ++next) {
        stamp_ns = std::llround(p.next[next].t * 1e9);
        core.on_sample(p.next[next], stamp_ns);
      }
    } else if (e.kind == "fix" && fixes) {
      twinspin_bus_GnssFix f{};
      f.stamp_ns = e.integer("stamp_ns", stamp_ns);
      f.latitude_rad = e.number("lat", all.config.estimator.latitude);
      f.longitude_rad = e.number("lon", 0.0);
      f.height_m = e.number("h", all.config.estimator.height);
      f.velocity_enu[0] = e.number("ve", 0.0);
      f.velocity_enu[1] = e.number("vn", 0.0);
      f.velocity_enu[2] = e.number("vu", 0.0);
      f.sigma_position_m = e.number("sigma_p", 2.0);
      f.sigma_velocity_mps = e.number("sigma_v", 0.1);
      core.gnss_fix(f, e.integer("now_ns", stamp_ns));  // received at the samples' clock unless the script says
    } else if (e.kind == "command" && commands) {
      std::string client = e.field("client") ? *e.field("client") : "fuzz";
      std::string name = e.field("name") ? *e.field("name") : "mode.autonomous";
      twinspin_bus_Command c{};
      c.request_id = static_cast<std::uint64_t>(e.integer("id", 1));
      c.client = client == "-" ? nullptr : client.data();
      c.name = name == "-" ? nullptr : name.data();
      c.has_heading = e.integer("has_heading", e.field("heading") ? 1 : 0) != 0;
      c.heading_rad = e.number("heading", 0.0);
      c.duration_s = e.number("duration_s", 0.0);
      c.table_rate = e.number("table_rate", 0.0);
      // Default: 1 ms after the last, saturating (a script may have set at_ns to the largest).
      constexpr std::int64_t kStep = 1'000'000;
      const std::int64_t after = command_ns > std::numeric_limits<std::int64_t>::max() - kStep
                                     ? std::numeric_limits<std::int64_t>::max()
                                     : command_ns + kStep;
      command_ns = e.integer("at_ns", after);
      const auto sender = static_cast<std::uint64_t>(e.integer("sender", 1));
      const daemon::CommandOutcome o = daemon::dispatch_command(c, sender, command_ns, guard, core);
      if (o.replied() && o.reason.empty()) std::abort();  // an answer always says what or why
    }
  }
}

}  // namespace twinspin::fuzz
