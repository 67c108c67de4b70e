#include "daemon/config.h"

#include <array>
#include <filesystem>
#include <numbers>
#include <optional>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "config/field_table.h"
#include "config/hardware_config.h"
#include "config/yaml_fields.h"
#include "daemon/embedded_config.h"
#include "fusion/encoder_calibration.h"
#include "fusion/units.h"
#include "sensors/hw/emulated_hw.h"

namespace twinspin::daemon {

using namespace config::yaml;

namespace {

/// dds.security, with the file names as written (resolved by resolve_security).
struct SecurityText {
  std::string dir = "dds-certs";
  std::string identity_ca = "ca.pem", permissions_ca = "ca.pem", governance = "governance.p7s";
  bus::Identity daemon{"twinspind.pem", "twinspind_key.pem", "twinspind_permissions.p7s"};
  bus::Identity ctl{"twinspinctl.pem", "twinspinctl_key.pem", "twinspinctl_permissions.p7s"};
};

std::string resolve(const std::filesystem::path& base, const std::string& p) {
  const std::filesystem::path path(p);
  return std::filesystem::absolute(path.is_absolute() ? path : base / path).lexically_normal().string();
}

void resolve_security(const SecurityText& t, const std::string& base_dir, bus::SecurityOptions& o) {
  const std::filesystem::path dir = resolve(base_dir.empty() ? "." : base_dir, t.dir);
  o.identity_ca = resolve(dir, t.identity_ca);
  o.permissions_ca = resolve(dir, t.permissions_ca);
  o.governance = resolve(dir, t.governance);
  const auto identity = [&](const bus::Identity& in, bus::Identity& out) {
    out = {resolve(dir, in.certificate), resolve(dir, in.private_key), resolve(dir, in.permissions)};
  };
  identity(t.daemon, o.daemon);
  identity(t.ctl, o.ctl);
}

/// root[key] when present, else root (for the line number of a whole-file error).
YAML::Node section(const YAML::Node& root, const char* key) {
  const YAML::Node n = root[key];
  return n.IsDefined() ? n : root;
}

/// The motor backends that drive tables need the sensor backend that reads their encoders;
/// a rig backend loads the hardware file.
void check_rig_backends(DaemonConfig& c, const std::string& file, const YAML::Node& root, const std::string& base_dir) {
  const bool rig_sensors = c.sensors == SensorBackendKind::kHardware || c.sensors == SensorBackendKind::kEmulated;
  const auto needs = [&](MotorBackendKind m, SensorBackendKind s, const char* name) {
    if (c.motor == m && c.sensors != s)
      fail(file, section(root, "motor"), "motor.backend",
           fmt::format("{0} needs sensors.backend: {0} (the table controllers follow its encoders)", name));
  };
  needs(MotorBackendKind::kHardware, SensorBackendKind::kHardware, "hardware");
  needs(MotorBackendKind::kEmulated, SensorBackendKind::kEmulated, "emulated");
  if (rig_sensors && c.motor == MotorBackendKind::kSim)
    fail(file, section(root, "motor"), "motor.backend",
         "sim drives the simulator's tables: use hardware, emulated or none");
  if (!rig_sensors) return;
  try {
    load_rig_hardware(c.rig, base_dir);
  } catch (const ConfigError& e) {
    fail(file, section(root, "rig"), "rig.hardware", e.what());
  }
}

/// The emulated rig (emulated_motion.h) has the gyros' g-sensitivity of the sim: keys but
/// not IMU B's time offset or the table ripple: its IMUs sample on the emulation's own
/// clock, and its tables are the emulated steppers. A config that asks for them is refused
/// rather than run without them.
void check_emulated_rig_errors(const DaemonConfig& c, const std::string& file, const YAML::Node& root) {
  const sim::SimOptions& o = c.sim.options;
  if (o.time_offset_b == 0.0 && o.time_offset_b_drift == 0.0 && o.table_ripple_amplitude == 0.0) return;
  const sim::RigErrorSettings& r = c.sim.rig_errors;
  const auto asks = [](const std::optional<double>& v) { return v && *v != 0.0; };
  const char* key = asks(r.time_offset_b_ms)          ? "sim.time_offset_b_ms"
                    : asks(r.time_offset_b_drift_ppm) ? "sim.time_offset_b_drift_ppm"
                    : asks(r.table_ripple_deg)        ? "sim.table_ripple_deg"
                                                      : "sim.rig";
  // The line of the key that asked (the sim: section's when it is not written there).
  const YAML::Node sim_node = section(root, "sim");
  const YAML::Node key_node = sim_node.IsMap() ? sim_node[std::string(key).substr(4)] : YAML::Node();
  fail(file, key_node.IsDefined() ? key_node : sim_node, key,
       fmt::format("sensors.backend: emulated does not emulate IMU B's time offset or the table ripple{} (its IMUs "
                   "sample on the emulation's clock, its tables are the emulated steppers); set them to 0 and give "
                   "the gyros' g-sensitivity alone with sim.gyro_g_sensitivity_dpsg, or use sensors.backend: sim",
                   r.preset == sim::RigPreset::kRealistic ? " (sim.rig: realistic has both)" : ""));
}

/// What a parse keeps besides the configuration: the security file names as written
/// (resolved once the whole file is read) and whether gnss.source was given.
struct ParseState {
  SecurityText security;
  bool gnss_source_set = false;
};

using O = DaemonConfig;
using config::Field;
namespace F = config::fields;
#define TS_GET(member) \
  [](auto& o) -> auto& { return o.member; }

template <class V>
using Names = std::vector<std::pair<std::string, V>>;

bool simulated(const O& c) { return c.sensors == SensorBackendKind::kSim || c.sensors == SensorBackendKind::kEmulated; }
bool emulated(const O& c) { return c.sensors == SensorBackendKind::kEmulated; }
bool rig_sensors(const O& c) {
  return c.sensors == SensorBackendKind::kHardware || c.sensors == SensorBackendKind::kEmulated;
}

/// A string of letters, digits and the characters of `also` only (may be empty).
template <class Get>
Field<O> word(std::string key, Get get, std::string also, std::string empty_text = "") {
  return {std::move(key),
          [=](const std::string& file, const YAML::Node& n, const std::string& k, O& o) {
            std::string& v = get(o);
            v = text(file, n, k, true);
            for (char ch : v) {
              if (!(std::isalnum(static_cast<unsigned char>(ch)) || also.find(ch) != std::string::npos)) {
                std::string allowed;
                for (char a : also) allowed += fmt::format("{}'{}'", allowed.empty() ? "" : ", ", a);
                const auto last = allowed.rfind(", ");
                if (last != std::string::npos) allowed.replace(last, 2, " and ");
                fail(file, n, k, fmt::format("'{}': only letters, digits, {} are allowed", v, allowed));
              }
            }
          },
          [=](const O& o) {
            const std::string& v = get(o);
            return v.empty() && !empty_text.empty() ? empty_text : v;
          }};
}

/// A key whose value is a section parsed and printed by its own module.
Field<O> section_field(std::string key,
                       std::function<void(const std::string&, const YAML::Node&, const std::string&, O&)> read,
                       std::function<std::vector<std::string>(const O&)> lines) {
  Field<O> f{std::move(key), std::move(read), {}};
  f.lines = std::move(lines);
  return f;
}

/// A number printed with a fixed text after it.
template <class Get>
Field<O> number_then(std::string key, Get get, double lo, double hi, const char* format, std::string after) {
  Field<O> f = F::number<O>(std::move(key), get, lo, hi);
  f.show = [=](const O& o) { return fmt::format(fmt::runtime(format), get(o)) + after; };
  return f;
}

/// dds.security.*: a path (no NUL) into the names as written; printed resolved.
Field<O> security_path(std::string key, ParseState* st, std::string SecurityText::*name_text,
                       std::string bus::SecurityOptions::*resolved) {
  Field<O> f{std::move(key),
             [=](const std::string& file, const YAML::Node& n, const std::string& k, O&) {
               std::string& out = st->security.*name_text;
               out = text(file, n, k);
               if (out.find('\0') != std::string::npos) fail(file, n, k, "a path may not contain NUL");
             },
             [=](const O& o) { return o.dds.security.*resolved; }};
  f.shown = [](const O& o) { return o.dds.security.enabled; };
  return f;
}
Field<O> identity_path(std::string key, ParseState* st, bus::Identity SecurityText::*id_text,
                       bus::Identity bus::SecurityOptions::*id, std::string bus::Identity::*part) {
  Field<O> f{std::move(key),
             [=](const std::string& file, const YAML::Node& n, const std::string& k, O&) {
               std::string& out = (st->security.*id_text).*part;
               out = text(file, n, k);
               if (out.find('\0') != std::string::npos) fail(file, n, k, "a path may not contain NUL");
             },
             [=](const O& o) { return (o.dds.security.*id).*part; }};
  f.shown = [](const O& o) { return o.dds.security.enabled; };
  return f;
}

/// Every key of the daemon's file once: how it is read and how its resolved value is
/// printed. `st` (only read by the readers) may be null for printing.
std::vector<Field<O>> daemon_fields(ParseState* st) {
  const auto in_sim = [](auto f) { return F::when<O>(simulated, std::move(f)); };
  const auto in_replay = [](auto f) {
    return F::when<O>([](const O& c) { return c.sensors == SensorBackendKind::kReplay; }, std::move(f));
  };
  const auto with_gpsd = [](auto f) {
    return F::when<O>([](const O& c) { return c.gnss.source == GnssSourceKind::kGpsd; }, std::move(f));
  };
  std::vector<Field<O>> t = {
      F::choice<O>("sensors.backend", TS_GET(sensors),
                   Names<SensorBackendKind>{{"sim", SensorBackendKind::kSim},
                                            {"replay", SensorBackendKind::kReplay},
                                            {"hardware", SensorBackendKind::kHardware},
                                            {"emulated", SensorBackendKind::kEmulated}}),
      F::choice<O>("motor.backend", TS_GET(motor),
                   Names<MotorBackendKind>{{"sim", MotorBackendKind::kSim},
                                           {"none", MotorBackendKind::kNone},
                                           {"hardware", MotorBackendKind::kHardware},
                                           {"emulated", MotorBackendKind::kEmulated}}),
      F::number<O>("motor.rate_hz", TS_GET(motor_rate_hz), 1.0, 1000.0, 1.0, "Hz"),
      section_field(
          "tables",
          [](const std::string& file, const YAML::Node& n, const std::string& k, O& c) {
            c.tables = config::parse_tables_node(n, file, k, c.tables);
          },
          [](const O& c) {
            return std::vector<std::string>{fmt::format("tables.a = {}", config::describe(c.tables.a)),
                                            fmt::format("tables.b = {}", config::describe(c.tables.b))};
          }),
      // ---- rig: the rig backends (daemon/rig_config.h) ----
      F::when<O>(rig_sensors, Field<O>{"rig.hardware",
                                       [](const std::string& file, const YAML::Node& n, const std::string& k, O& c) {
                                         c.rig.hardware_file = text(file, n, k);
                                       },
                                       {},
                                       [](const O& c) {
                                         std::vector<std::string> out = {
                                             fmt::format("rig.hardware = {}", c.rig.hardware_file)};
                                         for (const auto& line : config::describe(c.rig.hardware))
                                           out.push_back("rig.hardware." + line);
                                         return out;
                                       }}),
      F::when<O>(rig_sensors, Field<O>{"rig.stall_retry_s",
                                       [](const std::string& file, const YAML::Node& n, const std::string& k, O& c) {
                                         c.rig.stall_retry_s = number(file, n, k, 0.0, 3600.0);
                                       },
                                       [](const O& c) {
                                         return fmt::format(
                                             "{:.4g} s{}", c.rig.stall_retry_s,
                                             c.rig.stall_retry_s == 0.0 ? " (a stalled table stays stopped)" : "");
                                       }}),
      F::when<O>(rig_sensors, Field<O>{"rig.realtime_priority",
                                       [](const std::string& file, const YAML::Node& n, const std::string& k, O& c) {
                                         c.rig.realtime_priority = static_cast<int>(integer(file, n, k, 0, 99));
                                       },
                                       [](const O& c) {
                                         return fmt::format(
                                             "{}{}", c.rig.realtime_priority,
                                             c.rig.realtime_priority == 0 ? " (no SCHED_FIFO)" : " (SCHED_FIFO)");
                                       }}),
      // ---- emulated: the emulated rig (sensors/hw/emulated_hw.h) ----
      F::when<O>(emulated, Field<O>{"emulated.table_start_deg",
                                    [](const std::string& file, const YAML::Node& n, const std::string& k, O& c) {
                                      if (!n.IsSequence() || n.size() != 2)
                                        fail(file, n, k, "expected [table_a_deg, table_b_deg]");
                                      for (std::size_t i = 0; i < 2; ++i)
                                        c.emulated.table_start[i] = number(file, n[i], k, -360.0, 360.0) * kDeg;
                                    },
                                    [](const O& c) {
                                      return fmt::format("[{:.4g}, {:.4g}] deg", c.emulated.table_start[0] / kDeg,
                                                         c.emulated.table_start[1] / kDeg);
                                    }}),
      F::when<O>(emulated,
                 section_field(
                     "emulated.faults",
                     [](const std::string& file, const YAML::Node& n, const std::string& k, O& c) {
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
                         c.emulated.faults.push_back(f);
                       }
                     },
                     [](const O& c) {
                       std::vector<std::string> out;
                       for (const auto& f : c.emulated.faults)
                         out.push_back(
                             fmt::format("emulated.faults: {} from {:.6g} s to {:.6g} s", f.name, f.from_s, f.to_s));
                       return out;
                     })),
      // ---- sim: the simulator (sensors/sim), shown with the sim and emulated backends ----
      in_sim(Field<O>{"sim.time_scale",
                      [](const std::string& file, const YAML::Node& n, const std::string& k, O& c) {
                        c.sim.time_scale = number(file, n, k, 0.0, 1000.0);
                      },
                      [](const O& c) {
                        return fmt::format(
                            "{:.4g} ({})", c.sim.time_scale,
                            c.sim.time_scale == 0.0 ? "virtual clock, as fast as possible" : "x real time");
                      }}),
      in_sim(F::number<O>("sim.duration_s", TS_GET(sim.options.duration), 1.0, 1e8, 1.0, "s", "{:.6g}")),
      in_sim(F::number<O>("sim.rate_hz", TS_GET(sim.options.rate_hz), 100.0, 1000.0, 1.0, "Hz", "{:.6g}")),
      in_sim(F::integer<O>("sim.seed", TS_GET(sim.options.seed), 0, 1LL << 62)),
      in_sim(Field<O>{"sim.scenario",
                      [](const std::string& file, const YAML::Node& n, const std::string& k, O& c) {
                        c.sim.options.profile.kind =
                            *sim::profile_kind_from_string(choice(file, n, k, {"paper", "still", "turns", "random"}));
                      },
                      [](const O& c) { return std::string(sim::to_string(c.sim.options.profile.kind)); }}),
      in_sim(F::number<O>("sim.still_s", TS_GET(sim.options.profile.still_duration), 0.0, 1e8, 1.0, "s", "{:.6g}")),
      in_sim(F::number<O>("sim.heading_deg", TS_GET(sim.options.profile.initial.heading), -360.0, 360.0, kDeg, "deg",
                          "{:.6g}")),
      in_sim(F::boolean<O>("sim.errors", TS_GET(sim.options.errors_enabled))),
      in_sim(Field<O>{"sim.encoder_harmonics_a_deg",
                      [](const std::string& file, const YAML::Node& n, const std::string& k, O& c) {
                        c.sim.options.encoder_harmonics_a = harmonic_table(file, n, k);
                      },
                      [](const O& c) { return harmonics_text(c.sim.options.encoder_harmonics_a) + " [k, deg, deg]"; }}),
      in_sim(Field<O>{"sim.encoder_harmonics_b_deg",
                      [](const std::string& file, const YAML::Node& n, const std::string& k, O& c) {
                        c.sim.options.encoder_harmonics_b = harmonic_table(file, n, k);
                      },
                      [](const O& c) { return harmonics_text(c.sim.options.encoder_harmonics_b) + " [k, deg, deg]"; }}),
      // The real-rig errors (MODEL.md §11): a preset and single values over it, read into
      // sim.rig_errors and applied to the options after the walk (the keys' order does not
      // matter); printed as resolved.
      in_sim(
          Field<O>{"sim.rig",
                   [](const std::string& file, const YAML::Node& n, const std::string& k, O& c) {
                     c.sim.rig_errors.preset = *sim::rig_preset_from_string(choice(file, n, k, {"paper", "realistic"}));
                   },
                   [](const O& c) { return std::string(sim::to_string(c.sim.rig_errors.preset)); }}),
      in_sim(Field<O>{
          "sim.gyro_g_sensitivity_dpsg",
          [](const std::string& file, const YAML::Node& n, const std::string& k, O& c) {
            c.sim.rig_errors.g_sensitivity_dpsg = number(file, n, k, 0.0, 10.0);
          },
          [](const O& c) { return fmt::format("{:.4g} deg/s/g", c.sim.options.gyro_g_sensitivity_sigma / kDpsPerG); }}),
      in_sim(Field<O>{"sim.time_offset_b_ms",
                      [](const std::string& file, const YAML::Node& n, const std::string& k, O& c) {
                        c.sim.rig_errors.time_offset_b_ms = number(file, n, k, -1000.0, 1000.0);
                      },
                      [](const O& c) { return fmt::format("{:.6g} ms", c.sim.options.time_offset_b * 1e3); }}),
      in_sim(Field<O>{"sim.time_offset_b_drift_ppm",
                      [](const std::string& file, const YAML::Node& n, const std::string& k, O& c) {
                        c.sim.rig_errors.time_offset_b_drift_ppm = number(file, n, k, -1000.0, 1000.0);
                      },
                      [](const O& c) { return fmt::format("{:.6g} ppm", c.sim.options.time_offset_b_drift * 1e6); }}),
      in_sim(
          Field<O>{"sim.table_ripple_deg",
                   [](const std::string& file, const YAML::Node& n, const std::string& k, O& c) {
                     c.sim.rig_errors.table_ripple_deg = number(file, n, k, 0.0, 1.0);
                   },
                   [](const O& c) { return fmt::format("{:.4g} deg", c.sim.options.table_ripple_amplitude / kDeg); }}),
      in_sim(Field<O>{"sim.table_ripple_hz",
                      [](const std::string& file, const YAML::Node& n, const std::string& k, O& c) {
                        const double hz = number(file, n, k, 0.0, 500.0);
                        if (!(hz > 0.0)) fail(file, n, k, "must be > 0 Hz");
                        c.sim.rig_errors.table_ripple_hz = hz;
                      },
                      [](const O& c) { return fmt::format("{:.6g} Hz", c.sim.options.table_ripple_frequency); }}),
      in_sim(section_field(
          "sim.dropouts",
          [](const std::string& file, const YAML::Node& n, const std::string& k, O& c) {
            if (!n.IsSequence()) fail(file, n, k, "expected a list of {imu, from_s, duration_s}");
            for (std::size_t i = 0; i < n.size(); ++i) {
              ImuDropout d;
              const std::string key = fmt::format("{}[{}]", k, i);
              walk(file, n[i], key,
                   {{"imu",
                     [&](auto& v, auto& kk) {
                       d.imu = choice(file, v, kk, {"a", "b"})[0];
                     }},
                    {"from_s", [&](auto& v, auto& kk) { d.from = number(file, v, kk, 0.0, 1e8); }},
                    {"duration_s", [&](auto& v, auto& kk) { d.duration = number(file, v, kk, 0.0, 1e8); }}});
              c.sim.dropouts.push_back(d);
            }
          },
          [](const O& c) {
            std::vector<std::string> out;
            for (const auto& d : c.sim.dropouts)
              out.push_back(
                  fmt::format("sim.dropouts: IMU {} missing from {:.6g} s for {:.6g} s", d.imu, d.from, d.duration));
            return out;
          })),
      // The simulated GNSS receiver (sensors/sim/gnss_simulator.h).
      in_sim(Field<O>{"sim.gnss_rate_hz",
                      [](const std::string& file, const YAML::Node& n, const std::string& k, O& c) {
                        c.sim.gnss.rate_hz = number(file, n, k, 0.0, 20.0);
                      },
                      [](const O& c) {
                        return fmt::format("{:.4g} Hz{}", c.sim.gnss.rate_hz,
                                           c.sim.gnss.rate_hz == 0.0 ? " (no GNSS)" : "");
                      }}),
      in_sim(F::number<O>("sim.gnss_velocity_sigma_mps", TS_GET(sim.gnss.sigma_v), 0.001, 10.0, 1.0, "m/s")),
      in_sim(F::number<O>("sim.gnss_position_sigma_m", TS_GET(sim.gnss.sigma_p), 0.0, 1000.0, 1.0, "m")),
      in_sim(F::number<O>("sim.gnss_outlier_probability", TS_GET(sim.gnss.outlier_probability), 0.0, 1.0)),
      in_sim(section_field(
          "sim.gnss_outages_s",
          [](const std::string& file, const YAML::Node& n, const std::string& k, O& c) {
            if (!n.IsSequence()) fail(file, n, k, "expected a list of [from_s, to_s]");
            for (std::size_t i = 0; i < n.size(); ++i) {
              const std::string key = fmt::format("{}[{}]", k, i);
              if (!n[i].IsSequence() || n[i].size() != 2) fail(file, n[i], key, "expected [from_s, to_s]");
              const double from = number(file, n[i][0], key, 0.0, 1e8);
              const double to = number(file, n[i][1], key, 0.0, 1e8);
              if (!(to > from)) fail(file, n[i], key, fmt::format("to_s {} must be after from_s {}", to, from));
              c.sim.gnss.outages.emplace_back(from, to);
            }
          },
          [](const O& c) {
            std::vector<std::string> out;
            for (const auto& [from, to] : c.sim.gnss.outages)
              out.push_back(fmt::format("sim.gnss_outages_s: no fix from {:.6g} s to {:.6g} s", from, to));
            return out;
          })),
      in_replay(F::text<O>("replay.file", TS_GET(replay.file), true)),
      in_replay(F::number<O>("replay.time_scale", TS_GET(replay.time_scale), 0.0, 1000.0)),
      section_field(
          "estimator",
          [](const std::string& file, const YAML::Node& n, const std::string& k, O& c) {
            c.estimator = config::parse_estimator_node(n, file, k, c.estimator);
          },
          [](const O& c) {
            std::vector<std::string> out;
            for (const auto& line : config::describe(c.estimator)) out.push_back("estimator." + line);
            return out;
          }),
      F::number<O>("publish.attitude_hz", TS_GET(publish.attitude_hz), 0.1, 1000.0, 1.0, "Hz"),
      F::number<O>("publish.estimates_hz", TS_GET(publish.estimates_hz), 0.1, 100.0, 1.0, "Hz"),
      F::number<O>("publish.health_hz", TS_GET(publish.health_hz), 0.1, 10.0, 1.0, "Hz"),
      F::boolean<O>("publish.samples", TS_GET(publish.samples)),
      F::integer<O>("publish.start_after_readers", TS_GET(publish.start_after_readers), 0, 64),
      F::boolean<O>("ros.enabled", TS_GET(publish.ros.enabled)),
      F::number<O>("ros.imu_hz", TS_GET(publish.ros.imu_hz), 0.1, 1000.0, 1.0, "Hz"),
      F::text<O>("ros.frame_id", TS_GET(publish.ros.frame_id), false),
      F::boolean<O>("ros.diagnostics", TS_GET(publish.ros.diagnostics)),
      F::integer<O>("dds.domain_id", TS_GET(dds.domain_id), 0, 230),
      F::integer<O>("dds.command_domain_id", TS_GET(dds.command_domain_id), 0, 230),
      word("dds.topic_prefix", TS_GET(dds.topic_prefix), "_/"),
      F::choice<O>(
          "dds.shared_memory", TS_GET(dds.transport.shared_memory),
          Names<bus::SharedMemory>{
              {"auto", bus::SharedMemory::kAuto}, {"on", bus::SharedMemory::kOn}, {"off", bus::SharedMemory::kOff}}),
      F::text<O>("dds.interface", TS_GET(dds.transport.interface), true, "(Cyclone's choice)"),
      F::boolean<O>("dds.multicast", TS_GET(dds.transport.multicast)),
      Field<O>{"dds.peers",
               [](const std::string& file, const YAML::Node& n, const std::string& k, O& c) {
                 if (!n.IsSequence()) fail(file, n, k, "expected a list of addresses");
                 c.dds.transport.peers.clear();
                 for (const auto& peer : n) c.dds.transport.peers.push_back(text(file, peer, k, true));
               },
               [](const O& c) {
                 std::string peers;
                 for (const auto& peer : c.dds.transport.peers) peers += (peers.empty() ? "" : ", ") + peer;
                 return "[" + peers + "]";
               }},
      F::boolean<O>("dds.security.enabled", TS_GET(dds.security.enabled)),
      // The directory the other names are relative to; printed as part of each resolved path.
      F::when<O>([](const O&) { return false; },
                 Field<O>{"dds.security.dir",
                          [st](const std::string& file, const YAML::Node& n, const std::string& k, O&) {
                            st->security.dir = text(file, n, k);
                            if (st->security.dir.find('\0') != std::string::npos)
                              fail(file, n, k, "a path may not contain NUL");
                          },
                          [](const O&) { return std::string(); }}),
      security_path("dds.security.identity_ca", st, &SecurityText::identity_ca, &bus::SecurityOptions::identity_ca),
      security_path("dds.security.permissions_ca", st, &SecurityText::permissions_ca,
                    &bus::SecurityOptions::permissions_ca),
      security_path("dds.security.governance", st, &SecurityText::governance, &bus::SecurityOptions::governance),
      identity_path("dds.security.certificate", st, &SecurityText::daemon, &bus::SecurityOptions::daemon,
                    &bus::Identity::certificate),
      identity_path("dds.security.private_key", st, &SecurityText::daemon, &bus::SecurityOptions::daemon,
                    &bus::Identity::private_key),
      identity_path("dds.security.permissions", st, &SecurityText::daemon, &bus::SecurityOptions::daemon,
                    &bus::Identity::permissions),
      identity_path("dds.security.ctl_certificate", st, &SecurityText::ctl, &bus::SecurityOptions::ctl,
                    &bus::Identity::certificate),
      identity_path("dds.security.ctl_private_key", st, &SecurityText::ctl, &bus::SecurityOptions::ctl,
                    &bus::Identity::private_key),
      identity_path("dds.security.ctl_permissions", st, &SecurityText::ctl, &bus::SecurityOptions::ctl,
                    &bus::Identity::permissions),
      F::number<O>("commands.rate_hz", TS_GET(commands.rate_hz), 0.01, 1000.0, 1.0, "commands/s per client"),
      F::number<O>("commands.burst", TS_GET(commands.burst), 1.0, 10000.0, 1.0, "commands"),
      Field<O>{"commands.remembered",
               [](const std::string& file, const YAML::Node& n, const std::string& k, O& c) {
                 c.commands.remembered = static_cast<std::size_t>(integer(file, n, k, 1, 65536));
               },
               [](const O& c) { return fmt::format("{} replies", c.commands.remembered); }},
      F::number<O>("gnss_input.max_future_s", TS_GET(gnss_input.max_future_s), 0.0, 10.0, 1.0, "s"),
      F::number<O>("gnss_input.max_age_s", TS_GET(gnss_input.max_age_s), 0.01, 60.0, 1.0, "s"),
      F::number<O>("gnss_input.max_speed_mps", TS_GET(gnss_input.max_speed_mps), 0.1, 10000.0, 1.0, "m/s"),
      Field<O>{"gnss.source",
               [st](const std::string& file, const YAML::Node& n, const std::string& k, O& c) {
                 const std::string src = choice(file, n, k, {"gpsd", "bus", "sim", "none"});
                 st->gnss_source_set = true;
                 c.gnss.source = src == "gpsd"  ? GnssSourceKind::kGpsd
                                 : src == "bus" ? GnssSourceKind::kBus
                                 : src == "sim" ? GnssSourceKind::kSim
                                                : GnssSourceKind::kNone;
               },
               [](const O& c) { return std::string(gnss_source_name(c.gnss.source)); }},
      with_gpsd(F::text<O>("gnss.gpsd.host", TS_GET(gnss.gpsd.host))),
      with_gpsd(Field<O>{"gnss.gpsd.port",
                         [](const std::string& file, const YAML::Node& n, const std::string& k, O& c) {
                           c.gnss.gpsd.port = std::to_string(integer(file, n, k, 1, 65535));
                         },
                         [](const O& c) { return c.gnss.gpsd.port; }}),
      with_gpsd(F::number<O>("gnss.gpsd.latency_s", TS_GET(gnss.gpsd.latency_s), 0.0, 5.0, 1.0, "s")),
      with_gpsd(
          F::number<O>("gnss.gpsd.max_clock_offset_s", TS_GET(gnss.gpsd.max_clock_offset_s), 0.0, 60.0, 1.0, "s")),
      with_gpsd(F::number<O>("gnss.gpsd.reconnect_s", TS_GET(gnss.gpsd.reconnect_s), 0.05, 60.0, 1.0, "s")),
      F::choice<O>("logging.level", TS_GET(logging.level),
                   Names<std::string>{
                       {"trace", "trace"}, {"debug", "debug"}, {"info", "info"}, {"warn", "warn"}, {"error", "error"}}),
      F::text<O>("logging.file", TS_GET(logging.file), true, "(stderr)"),
      Field<O>{"threads.sample_queue",
               [](const std::string& file, const YAML::Node& n, const std::string& k, O& c) {
                 c.sample_queue = static_cast<std::size_t>(integer(file, n, k, 16, 1 << 20));
               },
               [](const O& c) { return fmt::format("{} samples", c.sample_queue); }},
      F::integer<O>("threads.bank", TS_GET(bank_threads), 1, static_cast<std::int64_t>(kMaxBankSize)),
      F::number<O>("threads.watchdog_stall_s", TS_GET(watchdog_stall_s), 0.1, 60.0, 1.0, "s"),
      F::number<O>("modes.gnss_timeout_s", TS_GET(gnss_timeout_s), 0.1, 60.0, 1.0, "s"),
      F::number<O>("modes.still_rate_dps", TS_GET(still_rate_dps), 0.0, 100.0, 1.0, "deg/s"),
      F::boolean<O>("state.enabled", TS_GET(state.enabled)),
      F::text<O>("state.file", TS_GET(state.file), true, "($STATE_DIRECTORY or /var/lib/twinspin)/learned.yaml"),
      F::number<O>("state.save_interval_s", TS_GET(state.save_interval_s), 1.0, 86400.0, 1.0, "s"),
      F::number<O>("state.max_age_h", TS_GET(state.max_age_s), 0.0, 24.0 * 3650, kHour, "h"),
      word("state.rig_id", TS_GET(state.rig_id), "-_.", "(a hash of the rig's configuration)"),
      F::number<O>("calibration.encoders.duration_s", TS_GET(calibration.duration_s), 10.0, 7200.0, 1.0, "s"),
      F::number<O>("calibration.encoders.rate_dps", TS_GET(calibration.rate), 1.0, 360.0, kDeg, "deg/s"),
      F::integer<O>("calibration.encoders.harmonics", TS_GET(calibration.harmonics), 1, kMaxCalibrationHarmonics),
      F::integer<O>("calibration.encoders.trend_degree", TS_GET(calibration.trend_degree), 0, kMaxTrendDegree),
      number_then("calibration.encoders.rate_tolerance", TS_GET(calibration.rate_tolerance), 0.01, 0.5, "{:.3g}",
                  " (fraction of the rate)"),
  };
  return t;
}
#undef TS_GET
}  // namespace

DaemonConfig parse_daemon_config(const std::string& yaml_text, const std::string& file, const std::string& base_dir) {
  DaemonConfig c;
  c.source = file;
  c.dds.security.enabled = true;
  ParseState st;
  const YAML::Node root = parse(yaml_text, file);
  if (root.IsNull()) {
    resolve_security(st.security, base_dir, c.dds.security);
    return c;
  }
  config::walk_fields(file, root, "", daemon_fields(&st), c);
  if (const double rev = c.calibration.duration_s * c.calibration.rate / (2.0 * std::numbers::pi); rev < 5.0) {
    fail(file, section(root, "calibration"), "calibration.encoders",
         fmt::format("duration_s x rate_dps gives {:.3g} revolutions; the fit needs at least 5", rev));
  }
  if (c.dds.domain_id == c.dds.command_domain_id) {
    fail(file, section(root, "dds"), "dds.command_domain_id",
         "must differ from dds.domain_id (commands never use shared memory)");
  }
  // A report without a speed error gets the estimator's sigma for fixes that report none.
  c.gnss.gpsd.sigma_velocity_mps = c.estimator.gnss.default_sigma_v;
  if (!st.gnss_source_set)
    c.gnss.source = c.sensors == SensorBackendKind::kSim ? GnssSourceKind::kSim : GnssSourceKind::kBus;
  if (c.gnss.source == GnssSourceKind::kSim && c.sensors != SensorBackendKind::kSim)
    fail(file, section(root, "gnss"), "gnss.source", "sim needs sensors.backend: sim (the simulator's receiver)");
  if (c.sensors == SensorBackendKind::kReplay && c.replay.file.empty())
    fail(file, section(root, "sensors"), "replay.file", "the replay backend needs a samples file");
  check_rig_backends(c, file, root, base_dir);
  resolve_security(st.security, base_dir, c.dds.security);
  // The simulated rig stands at the estimator's site; its tables turn by the laws the motor drives.
  c.sim.options.table_a = c.tables.a;
  c.sim.options.table_b = c.tables.b;
  c.sim.options.lat = c.estimator.latitude;
  c.sim.options.height = c.estimator.height;
  c.sim.rig_errors.apply(c.sim.options);
  if (c.sensors == SensorBackendKind::kEmulated) check_emulated_rig_errors(c, file, root);
  try {
    sim::validate(c.sim.options);
    sim::validate(c.sim.gnss);
  } catch (const std::invalid_argument& e) {
    fail(file, section(root, "sim"), "sim", e.what());
  }
  return c;
}

std::string_view gnss_source_name(GnssSourceKind k) {
  switch (k) {
    case GnssSourceKind::kNone: return "none";
    case GnssSourceKind::kSim: return "sim";
    case GnssSourceKind::kBus: return "bus";
    case GnssSourceKind::kGpsd: return "gpsd";
  }
  return "?";
}

std::uint8_t gnss_source_code(GnssSourceKind k) {
  switch (k) {
    case GnssSourceKind::kNone: return twinspin_bus_GNSS_SOURCE_NONE;
    case GnssSourceKind::kSim: return twinspin_bus_GNSS_SOURCE_SIM;
    case GnssSourceKind::kBus: return twinspin_bus_GNSS_SOURCE_BUS;
    case GnssSourceKind::kGpsd: return twinspin_bus_GNSS_SOURCE_GPSD;
  }
  return twinspin_bus_GNSS_SOURCE_NONE;
}

DaemonConfig load_daemon_config(const std::string& path) {
  DaemonConfig c = parse_daemon_config(read_file(path), path, std::filesystem::path(path).parent_path().string());
  c.source_is_file = true;
  return c;
}

DaemonConfig embedded_daemon_config() {
  return parse_daemon_config(kEmbeddedConfig, "(embedded config/sim.yaml)", kEmbeddedConfigDir);
}

std::vector<std::string> describe(const DaemonConfig& c) {
  std::vector<std::string> out = {fmt::format("config = {}", c.source)};
  for (std::string& line : config::describe_fields(daemon_fields(nullptr), c)) out.push_back(std::move(line));
  return out;
}

}  // namespace twinspin::daemon
