#include "daemon/config.h"

#include <array>
#include <filesystem>
#include <numbers>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "config/yaml_fields.h"
#include "daemon/embedded_config.h"
#include "fusion/encoder_calibration.h"

namespace twinspin::daemon {

using namespace config::yaml;

namespace {

constexpr double kDeg = sim::kDeg;

std::map<std::string, Handler> sim_keys(const std::string& file, SimConfig& s) {
  sim::SimOptions& o = s.options;
  return {
      {"time_scale", [&](auto& n, auto& k) { s.time_scale = number(file, n, k, 0.0, 1000.0); }},
      {"duration_s", [&](auto& n, auto& k) { o.duration = number(file, n, k, 1.0, 1e8); }},
      {"rate_hz", [&](auto& n, auto& k) { o.rate_hz = number(file, n, k, 100.0, 1000.0); }},
      {"seed", [&](auto& n, auto& k) { o.seed = static_cast<std::uint64_t>(integer(file, n, k, 0, 1LL << 62)); }},
      {"scenario",
       [&](auto& n, auto& k) {
         o.profile.kind = *sim::profile_kind_from_string(choice(file, n, k, {"paper", "still", "turns", "random"}));
       }},
      {"still_s", [&](auto& n, auto& k) { o.profile.still_duration = number(file, n, k, 0.0, 1e8); }},
      {"heading_deg", [&](auto& n, auto& k) { o.profile.initial.heading = number(file, n, k, -360.0, 360.0) * kDeg; }},
      {"errors", [&](auto& n, auto& k) { o.errors_enabled = boolean(file, n, k); }},
      {"encoder_harmonics_a_deg", [&](auto& n, auto& k) { o.encoder_harmonics_a = harmonic_table(file, n, k); }},
      {"encoder_harmonics_b_deg", [&](auto& n, auto& k) { o.encoder_harmonics_b = harmonic_table(file, n, k); }},
      // The real-rig errors (MODEL.md §11): a preset and single values over it.
      {"rig",
       [&](auto& n, auto& k) {
         s.rig_errors.preset = *sim::rig_preset_from_string(choice(file, n, k, {"paper", "realistic"}));
       }},
      {"gyro_g_sensitivity_dpsg",
       [&](auto& n, auto& k) { s.rig_errors.g_sensitivity_dpsg = number(file, n, k, 0.0, 10.0); }},
      {"time_offset_b_ms",
       [&](auto& n, auto& k) { s.rig_errors.time_offset_b_ms = number(file, n, k, -1000.0, 1000.0); }},
      {"time_offset_b_drift_ppm",
       [&](auto& n, auto& k) { s.rig_errors.time_offset_b_drift_ppm = number(file, n, k, -1000.0, 1000.0); }},
      {"table_ripple_deg", [&](auto& n, auto& k) { s.rig_errors.table_ripple_deg = number(file, n, k, 0.0, 1.0); }},
      {"table_ripple_hz",
       [&](auto& n, auto& k) {
         const double hz = number(file, n, k, 0.0, 500.0);
         if (!(hz > 0.0)) fail(file, n, k, "must be > 0 Hz");
         s.rig_errors.table_ripple_hz = hz;
       }},
      {"dropouts",
       [&](auto& n, auto& k) {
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
           s.dropouts.push_back(d);
         }
       }},
      // The simulated GNSS receiver (sensors/sim/gnss_simulator.h).
      {"gnss_rate_hz", [&](auto& n, auto& k) { s.gnss.rate_hz = number(file, n, k, 0.0, 20.0); }},
      {"gnss_velocity_sigma_mps", [&](auto& n, auto& k) { s.gnss.sigma_v = number(file, n, k, 0.001, 10.0); }},
      {"gnss_position_sigma_m", [&](auto& n, auto& k) { s.gnss.sigma_p = number(file, n, k, 0.0, 1000.0); }},
      {"gnss_outlier_probability",
       [&](auto& n, auto& k) { s.gnss.outlier_probability = number(file, n, k, 0.0, 1.0); }},
      {"gnss_outages_s",
       [&](auto& n, auto& k) {
         if (!n.IsSequence()) fail(file, n, k, "expected a list of [from_s, to_s]");
         for (std::size_t i = 0; i < n.size(); ++i) {
           const std::string key = fmt::format("{}[{}]", k, i);
           if (!n[i].IsSequence() || n[i].size() != 2) fail(file, n[i], key, "expected [from_s, to_s]");
           const double from = number(file, n[i][0], key, 0.0, 1e8);
           const double to = number(file, n[i][1], key, 0.0, 1e8);
           if (!(to > from)) fail(file, n[i], key, fmt::format("to_s {} must be after from_s {}", to, from));
           s.gnss.outages.emplace_back(from, to);
         }
       }},
  };
}

std::map<std::string, Handler> dds_keys(const std::string& file, DdsConfig& d) {
  bus::TransportOptions& t = d.transport;
  return {
      {"domain_id", [&](auto& n, auto& k) { d.domain_id = static_cast<int>(integer(file, n, k, 0, 230)); }},
      {"command_domain_id",
       [&](auto& n, auto& k) { d.command_domain_id = static_cast<int>(integer(file, n, k, 0, 230)); }},
      {"topic_prefix",
       [&](auto& n, auto& k) {
         d.topic_prefix = text(file, n, k, true);
         for (char c : d.topic_prefix) {
           if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '/' || c == '_'))
             fail(file, n, k, fmt::format("'{}': only letters, digits, '_' and '/' are allowed", d.topic_prefix));
         }
       }},
      {"shared_memory",
       [&](auto& n, auto& k) {
         const std::string v = choice(file, n, k, {"auto", "on", "off"});
         t.shared_memory = v == "on"    ? bus::SharedMemory::kOn
                           : v == "off" ? bus::SharedMemory::kOff
                                        : bus::SharedMemory::kAuto;
       }},
      {"interface", [&](auto& n, auto& k) { t.interface = text(file, n, k, true); }},
      {"multicast", [&](auto& n, auto& k) { t.multicast = boolean(file, n, k); }},
      {"peers",
       [&](auto& n, auto& k) {
         if (!n.IsSequence()) fail(file, n, k, "expected a list of addresses");
         t.peers.clear();
         for (const auto& p : n) t.peers.push_back(text(file, p, k, true));
       }},
  };
}

/// dds.security, with the file names as written (resolved by resolve_security).
struct SecurityText {
  std::string dir = "dds-certs";
  std::string identity_ca = "ca.pem", permissions_ca = "ca.pem", governance = "governance.p7s";
  bus::Identity daemon{"twinspind.pem", "twinspind_key.pem", "twinspind_permissions.p7s"};
  bus::Identity ctl{"twinspinctl.pem", "twinspinctl_key.pem", "twinspinctl_permissions.p7s"};
};

std::map<std::string, Handler> security_keys(const std::string& file, bool& enabled, SecurityText& t) {
  const auto path = [&](std::string& out) {
    return [&file, &out](auto& n, auto& k) {
      out = text(file, n, k);
      if (out.find('\0') != std::string::npos) fail(file, n, k, "a path may not contain NUL");
    };
  };
  return {
      {"enabled", [&](auto& n, auto& k) { enabled = boolean(file, n, k); }},
      {"dir", path(t.dir)},
      {"identity_ca", path(t.identity_ca)},
      {"permissions_ca", path(t.permissions_ca)},
      {"governance", path(t.governance)},
      {"certificate", path(t.daemon.certificate)},
      {"private_key", path(t.daemon.private_key)},
      {"permissions", path(t.daemon.permissions)},
      {"ctl_certificate", path(t.ctl.certificate)},
      {"ctl_private_key", path(t.ctl.private_key)},
      {"ctl_permissions", path(t.ctl.permissions)},
  };
}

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

std::map<std::string, Handler> state_keys(const std::string& file, StateConfig& s) {
  return {
      {"enabled", [&](auto& n, auto& k) { s.enabled = boolean(file, n, k); }},
      {"file", [&](auto& n, auto& k) { s.file = text(file, n, k, true); }},
      {"save_interval_s", [&](auto& n, auto& k) { s.save_interval_s = number(file, n, k, 1.0, 86400.0); }},
      {"max_age_h", [&](auto& n, auto& k) { s.max_age_s = number(file, n, k, 0.0, 24.0 * 3650) * 3600.0; }},
      {"rig_id",
       [&](auto& n, auto& k) {
         s.rig_id = text(file, n, k, true);
         for (char c : s.rig_id) {
           if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.'))
             fail(file, n, k, fmt::format("'{}': only letters, digits, '-', '_' and '.' are allowed", s.rig_id));
         }
       }},
  };
}

std::map<std::string, Handler> calibration_keys(const std::string& file, CalibrationConfig& c) {
  return {
      {"duration_s", [&](auto& n, auto& k) { c.duration_s = number(file, n, k, 10.0, 7200.0); }},
      {"rate_dps", [&](auto& n, auto& k) { c.rate = number(file, n, k, 1.0, 360.0) * kDeg; }},
      {"harmonics",
       [&](auto& n, auto& k) { c.harmonics = static_cast<int>(integer(file, n, k, 1, kMaxCalibrationHarmonics)); }},
      {"trend_degree",
       [&](auto& n, auto& k) { c.trend_degree = static_cast<int>(integer(file, n, k, 0, kMaxTrendDegree)); }},
      {"rate_tolerance", [&](auto& n, auto& k) { c.rate_tolerance = number(file, n, k, 0.01, 0.5); }},
  };
}

std::map<std::string, Handler> gpsd_keys(const std::string& file, GpsdOptions& g) {
  return {
      {"host", [&](auto& n, auto& k) { g.host = text(file, n, k); }},
      {"port", [&](auto& n, auto& k) { g.port = std::to_string(integer(file, n, k, 1, 65535)); }},
      {"latency_s", [&](auto& n, auto& k) { g.latency_s = number(file, n, k, 0.0, 5.0); }},
      {"max_clock_offset_s", [&](auto& n, auto& k) { g.max_clock_offset_s = number(file, n, k, 0.0, 60.0); }},
      {"reconnect_s", [&](auto& n, auto& k) { g.reconnect_s = number(file, n, k, 0.05, 60.0); }},
  };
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

}  // namespace

DaemonConfig parse_daemon_config(const std::string& yaml_text, const std::string& file, const std::string& base_dir) {
  DaemonConfig c;
  c.source = file;
  c.dds.security.enabled = true;
  SecurityText security;
  bool gnss_source_set = false;
  const YAML::Node root = parse(yaml_text, file);
  if (root.IsNull()) {
    resolve_security(security, base_dir, c.dds.security);
    return c;
  }
  walk(
      file, root, "",
      {{"sensors",
        [&](auto& n, auto& k) {
          walk(file, n, k, {{"backend", [&](auto& v, auto& kk) {
                               const std::string b = choice(file, v, kk, {"sim", "replay", "hardware", "emulated"});
                               c.sensors = b == "replay"     ? SensorBackendKind::kReplay
                                           : b == "hardware" ? SensorBackendKind::kHardware
                                           : b == "emulated" ? SensorBackendKind::kEmulated
                                                             : SensorBackendKind::kSim;
                             }}});
        }},
       {"motor",
        [&](auto& n, auto& k) {
          walk(file, n, k,
               {{"backend",
                 [&](auto& v, auto& kk) {
                   const std::string b = choice(file, v, kk, {"sim", "none", "hardware", "emulated"});
                   c.motor = b == "none"       ? MotorBackendKind::kNone
                             : b == "hardware" ? MotorBackendKind::kHardware
                             : b == "emulated" ? MotorBackendKind::kEmulated
                                               : MotorBackendKind::kSim;
                 }},
                {"rate_hz", [&](auto& v, auto& kk) { c.motor_rate_hz = number(file, v, kk, 1.0, 1000.0); }}});
        }},
       {"tables", [&](auto& n, auto& k) { c.tables = config::parse_tables_node(n, file, k, c.tables); }},
       {"sim", [&](auto& n, auto& k) { walk(file, n, k, sim_keys(file, c.sim)); }},
       {"rig", [&](auto& n, auto& k) { walk(file, n, k, rig_keys(file, c.rig)); }},
       {"emulated", [&](auto& n, auto& k) { walk(file, n, k, emulated_keys(file, c.emulated)); }},
       {"replay",
        [&](auto& n, auto& k) {
          walk(file, n, k,
               {{"file", [&](auto& v, auto& kk) { c.replay.file = text(file, v, kk, true); }},
                {"time_scale", [&](auto& v, auto& kk) { c.replay.time_scale = number(file, v, kk, 0.0, 1000.0); }}});
        }},
       {"estimator", [&](auto& n, auto& k) { c.estimator = config::parse_estimator_node(n, file, k, c.estimator); }},
       {"publish",
        [&](auto& n, auto& k) {
          walk(file, n, k,
               {{"attitude_hz", [&](auto& v, auto& kk) { c.publish.attitude_hz = number(file, v, kk, 0.1, 1000.0); }},
                {"estimates_hz", [&](auto& v, auto& kk) { c.publish.estimates_hz = number(file, v, kk, 0.1, 100.0); }},
                {"health_hz", [&](auto& v, auto& kk) { c.publish.health_hz = number(file, v, kk, 0.1, 10.0); }},
                {"samples", [&](auto& v, auto& kk) { c.publish.samples = boolean(file, v, kk); }},
                {"start_after_readers", [&](auto& v, auto& kk) {
                   c.publish.start_after_readers = static_cast<int>(integer(file, v, kk, 0, 64));
                 }}});
        }},
       {"ros",
        [&](auto& n, auto& k) {
          walk(file, n, k,
               {{"enabled", [&](auto& v, auto& kk) { c.publish.ros.enabled = boolean(file, v, kk); }},
                {"imu_hz", [&](auto& v, auto& kk) { c.publish.ros.imu_hz = number(file, v, kk, 0.1, 1000.0); }},
                {"frame_id", [&](auto& v, auto& kk) { c.publish.ros.frame_id = text(file, v, kk, false); }},
                {"diagnostics", [&](auto& v, auto& kk) { c.publish.ros.diagnostics = boolean(file, v, kk); }}});
        }},
       {"dds",
        [&](auto& n, auto& k) {
          auto keys = dds_keys(file, c.dds);
          keys.emplace("security", [&](auto& v, auto& kk) {
            walk(file, v, kk, security_keys(file, c.dds.security.enabled, security));
          });
          walk(file, n, k, keys);
        }},
       {"commands",
        [&](auto& n, auto& k) {
          walk(file, n, k,
               {{"rate_hz", [&](auto& v, auto& kk) { c.commands.rate_hz = number(file, v, kk, 0.01, 1000.0); }},
                {"burst", [&](auto& v, auto& kk) { c.commands.burst = number(file, v, kk, 1.0, 10000.0); }},
                {"remembered", [&](auto& v, auto& kk) {
                   c.commands.remembered = static_cast<std::size_t>(integer(file, v, kk, 1, 65536));
                 }}});
        }},
       {"gnss_input",
        [&](auto& n, auto& k) {
          walk(
              file, n, k,
              {{"max_future_s", [&](auto& v, auto& kk) { c.gnss_input.max_future_s = number(file, v, kk, 0.0, 10.0); }},
               {"max_age_s", [&](auto& v, auto& kk) { c.gnss_input.max_age_s = number(file, v, kk, 0.01, 60.0); }},
               {"max_speed_mps",
                [&](auto& v, auto& kk) { c.gnss_input.max_speed_mps = number(file, v, kk, 0.1, 10000.0); }}});
        }},
       {"gnss",
        [&](auto& n, auto& k) {
          walk(file, n, k,
               {{"source",
                 [&](auto& v, auto& kk) {
                   const std::string src = choice(file, v, kk, {"gpsd", "bus", "sim", "none"});
                   gnss_source_set = true;
                   c.gnss.source = src == "gpsd"  ? GnssSourceKind::kGpsd
                                   : src == "bus" ? GnssSourceKind::kBus
                                   : src == "sim" ? GnssSourceKind::kSim
                                                  : GnssSourceKind::kNone;
                 }},
                {"gpsd", [&](auto& v, auto& kk) { walk(file, v, kk, gpsd_keys(file, c.gnss.gpsd)); }}});
        }},
       {"logging",
        [&](auto& n, auto& k) {
          walk(file, n, k,
               {{"level",
                 [&](auto& v, auto& kk) {
                   c.logging.level = choice(file, v, kk, {"trace", "debug", "info", "warn", "error"});
                 }},
                {"file", [&](auto& v, auto& kk) { c.logging.file = text(file, v, kk, true); }}});
        }},
       {"threads",
        [&](auto& n, auto& k) {
          walk(file, n, k,
               {{"sample_queue",
                 [&](auto& v, auto& kk) {
                   c.sample_queue = static_cast<std::size_t>(integer(file, v, kk, 16, 1 << 20));
                 }},
                {"watchdog_stall_s", [&](auto& v, auto& kk) { c.watchdog_stall_s = number(file, v, kk, 0.1, 60.0); }}});
        }},
       {"modes",
        [&](auto& n, auto& k) {
          walk(file, n, k,
               {{"gnss_timeout_s", [&](auto& v, auto& kk) { c.gnss_timeout_s = number(file, v, kk, 0.1, 60.0); }},
                {"still_rate_dps", [&](auto& v, auto& kk) { c.still_rate_dps = number(file, v, kk, 0.0, 100.0); }}});
        }},
       {"state", [&](auto& n, auto& k) { walk(file, n, k, state_keys(file, c.state)); }},
       {"calibration", [&](auto& n, auto& k) {
          walk(file, n, k,
               {{"encoders", [&](auto& v, auto& kk) { walk(file, v, kk, calibration_keys(file, c.calibration)); }}});
        }}});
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
  if (!gnss_source_set)
    c.gnss.source = c.sensors == SensorBackendKind::kSim ? GnssSourceKind::kSim : GnssSourceKind::kBus;
  if (c.gnss.source == GnssSourceKind::kSim && c.sensors != SensorBackendKind::kSim)
    fail(file, section(root, "gnss"), "gnss.source", "sim needs sensors.backend: sim (the simulator's receiver)");
  if (c.sensors == SensorBackendKind::kReplay && c.replay.file.empty())
    fail(file, section(root, "sensors"), "replay.file", "the replay backend needs a samples file");
  check_rig_backends(c, file, root, base_dir);
  resolve_security(security, base_dir, c.dds.security);
  // The simulated rig stands at the estimator's site; its tables turn by the laws the motor drives.
  c.sim.options.table_a = c.tables.a;
  c.sim.options.table_b = c.tables.b;
  c.sim.options.lat = c.estimator.latitude;
  c.sim.options.height = c.estimator.height;
  c.sim.rig_errors.apply(c.sim.options);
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
  static constexpr std::array<const char*, 4> kSensors = {"sim", "replay", "hardware", "emulated"};
  static constexpr std::array<const char*, 4> kMotor = {"sim", "none", "hardware", "emulated"};
  const char* sensors = kSensors.at(static_cast<std::size_t>(c.sensors));
  const char* motor = kMotor.at(static_cast<std::size_t>(c.motor));
  const auto& s = c.sim.options;
  const auto& t = c.dds.transport;
  std::string peers;
  for (const auto& p : t.peers) peers += (peers.empty() ? "" : ", ") + p;
  std::vector<std::string> out = {
      fmt::format("config = {}", c.source),
      fmt::format("sensors.backend = {}", sensors),
      fmt::format("motor.backend = {}", motor),
      fmt::format("motor.rate_hz = {:.4g} Hz", c.motor_rate_hz),
      fmt::format("tables.a = {}", config::describe(c.tables.a)),
      fmt::format("tables.b = {}", config::describe(c.tables.b)),
  };
  if (c.sensors == SensorBackendKind::kHardware || c.sensors == SensorBackendKind::kEmulated) {
    for (const auto& line : describe(c.rig)) out.push_back(line);
  }
  if (c.sensors == SensorBackendKind::kEmulated) {
    for (const auto& line : describe(c.emulated)) out.push_back(line);
  }
  if (c.sensors == SensorBackendKind::kSim || c.sensors == SensorBackendKind::kEmulated) {
    out.push_back(fmt::format("sim.time_scale = {:.4g} ({})", c.sim.time_scale,
                              c.sim.time_scale == 0.0 ? "virtual clock, as fast as possible" : "x real time"));
    out.push_back(fmt::format("sim.duration_s = {:.6g} s", s.duration));
    out.push_back(fmt::format("sim.rate_hz = {:.6g} Hz", s.rate_hz));
    out.push_back(fmt::format("sim.seed = {}", s.seed));
    out.push_back(fmt::format("sim.scenario = {}", sim::to_string(s.profile.kind)));
    out.push_back(fmt::format("sim.still_s = {:.6g} s", s.profile.still_duration));
    out.push_back(fmt::format("sim.heading_deg = {:.6g} deg", s.profile.initial.heading / kDeg));
    out.push_back(fmt::format("sim.errors = {}", s.errors_enabled));
    out.push_back(fmt::format("sim.encoder_harmonics_a_deg = {} [k, deg, deg]", harmonics_text(s.encoder_harmonics_a)));
    out.push_back(fmt::format("sim.encoder_harmonics_b_deg = {} [k, deg, deg]", harmonics_text(s.encoder_harmonics_b)));
    out.push_back(fmt::format("sim.rig = {}", sim::to_string(c.sim.rig_errors.preset)));
    out.push_back(
        fmt::format("sim.gyro_g_sensitivity_dpsg = {:.4g} deg/s/g", s.gyro_g_sensitivity_sigma / sim::kDpsPerG));
    out.push_back(fmt::format("sim.time_offset_b_ms = {:.6g} ms", s.time_offset_b * 1e3));
    out.push_back(fmt::format("sim.time_offset_b_drift_ppm = {:.6g} ppm", s.time_offset_b_drift * 1e6));
    out.push_back(fmt::format("sim.table_ripple_deg = {:.4g} deg", s.table_ripple_amplitude / kDeg));
    out.push_back(fmt::format("sim.table_ripple_hz = {:.6g} Hz", s.table_ripple_frequency));
    for (const auto& d : c.sim.dropouts)
      out.push_back(fmt::format("sim.dropouts: IMU {} missing from {:.6g} s for {:.6g} s", d.imu, d.from, d.duration));
    const sim::GnssOptions& g = c.sim.gnss;
    out.push_back(fmt::format("sim.gnss_rate_hz = {:.4g} Hz{}", g.rate_hz, g.rate_hz == 0.0 ? " (no GNSS)" : ""));
    out.push_back(fmt::format("sim.gnss_velocity_sigma_mps = {:.4g} m/s", g.sigma_v));
    out.push_back(fmt::format("sim.gnss_position_sigma_m = {:.4g} m", g.sigma_p));
    out.push_back(fmt::format("sim.gnss_outlier_probability = {:.4g}", g.outlier_probability));
    for (const auto& [from, to] : g.outages)
      out.push_back(fmt::format("sim.gnss_outages_s: no fix from {:.6g} s to {:.6g} s", from, to));
  } else if (c.sensors == SensorBackendKind::kReplay) {
    out.push_back(fmt::format("replay.file = {}", c.replay.file));
    out.push_back(fmt::format("replay.time_scale = {:.4g}", c.replay.time_scale));
  }
  for (const auto& line : config::describe(c.estimator)) out.push_back("estimator." + line);
  out.push_back(fmt::format("publish.attitude_hz = {:.4g} Hz", c.publish.attitude_hz));
  out.push_back(fmt::format("publish.estimates_hz = {:.4g} Hz", c.publish.estimates_hz));
  out.push_back(fmt::format("publish.health_hz = {:.4g} Hz", c.publish.health_hz));
  out.push_back(fmt::format("publish.samples = {}", c.publish.samples));
  out.push_back(fmt::format("publish.start_after_readers = {}", c.publish.start_after_readers));
  out.push_back(fmt::format("ros.enabled = {}", c.publish.ros.enabled));
  out.push_back(fmt::format("ros.imu_hz = {:.4g} Hz", c.publish.ros.imu_hz));
  out.push_back(fmt::format("ros.frame_id = {}", c.publish.ros.frame_id));
  out.push_back(fmt::format("ros.diagnostics = {}", c.publish.ros.diagnostics));
  out.push_back(fmt::format("dds.domain_id = {}", c.dds.domain_id));
  out.push_back(fmt::format("dds.command_domain_id = {}", c.dds.command_domain_id));
  out.push_back(fmt::format("dds.topic_prefix = {}", c.dds.topic_prefix));
  out.push_back(fmt::format("dds.shared_memory = {}", t.shared_memory == bus::SharedMemory::kOn    ? "on"
                                                      : t.shared_memory == bus::SharedMemory::kOff ? "off"
                                                                                                   : "auto"));
  out.push_back(fmt::format("dds.interface = {}", t.interface.empty() ? "(Cyclone's choice)" : t.interface));
  out.push_back(fmt::format("dds.multicast = {}", t.multicast));
  out.push_back(fmt::format("dds.peers = [{}]", peers));
  const bus::SecurityOptions& sec = c.dds.security;
  out.push_back(fmt::format("dds.security.enabled = {}", sec.enabled));
  if (sec.enabled) {
    out.push_back(fmt::format("dds.security.identity_ca = {}", sec.identity_ca));
    out.push_back(fmt::format("dds.security.permissions_ca = {}", sec.permissions_ca));
    out.push_back(fmt::format("dds.security.governance = {}", sec.governance));
    out.push_back(fmt::format("dds.security.certificate = {}", sec.daemon.certificate));
    out.push_back(fmt::format("dds.security.private_key = {}", sec.daemon.private_key));
    out.push_back(fmt::format("dds.security.permissions = {}", sec.daemon.permissions));
    out.push_back(fmt::format("dds.security.ctl_certificate = {}", sec.ctl.certificate));
    out.push_back(fmt::format("dds.security.ctl_private_key = {}", sec.ctl.private_key));
    out.push_back(fmt::format("dds.security.ctl_permissions = {}", sec.ctl.permissions));
  }
  out.push_back(fmt::format("commands.rate_hz = {:.4g} commands/s per client", c.commands.rate_hz));
  out.push_back(fmt::format("commands.burst = {:.4g} commands", c.commands.burst));
  out.push_back(fmt::format("commands.remembered = {} replies", c.commands.remembered));
  out.push_back(fmt::format("gnss_input.max_future_s = {:.4g} s", c.gnss_input.max_future_s));
  out.push_back(fmt::format("gnss_input.max_age_s = {:.4g} s", c.gnss_input.max_age_s));
  out.push_back(fmt::format("gnss_input.max_speed_mps = {:.4g} m/s", c.gnss_input.max_speed_mps));
  out.push_back(fmt::format("gnss.source = {}", gnss_source_name(c.gnss.source)));
  if (c.gnss.source == GnssSourceKind::kGpsd) {
    const GpsdOptions& g = c.gnss.gpsd;
    out.push_back(fmt::format("gnss.gpsd.host = {}", g.host));
    out.push_back(fmt::format("gnss.gpsd.port = {}", g.port));
    out.push_back(fmt::format("gnss.gpsd.latency_s = {:.4g} s", g.latency_s));
    out.push_back(fmt::format("gnss.gpsd.max_clock_offset_s = {:.4g} s", g.max_clock_offset_s));
    out.push_back(fmt::format("gnss.gpsd.reconnect_s = {:.4g} s", g.reconnect_s));
  }
  out.push_back(fmt::format("logging.level = {}", c.logging.level));
  out.push_back(fmt::format("logging.file = {}", c.logging.file.empty() ? "(stderr)" : c.logging.file));
  out.push_back(fmt::format("threads.sample_queue = {} samples", c.sample_queue));
  out.push_back(fmt::format("threads.watchdog_stall_s = {:.4g} s", c.watchdog_stall_s));
  out.push_back(fmt::format("modes.gnss_timeout_s = {:.4g} s", c.gnss_timeout_s));
  out.push_back(fmt::format("modes.still_rate_dps = {:.4g} deg/s", c.still_rate_dps));
  out.push_back(fmt::format("state.enabled = {}", c.state.enabled));
  out.push_back(fmt::format(
      "state.file = {}", c.state.file.empty() ? "($STATE_DIRECTORY or /var/lib/twinspin)/learned.yaml" : c.state.file));
  out.push_back(fmt::format("state.save_interval_s = {:.4g} s", c.state.save_interval_s));
  out.push_back(fmt::format("state.max_age_h = {:.4g} h", c.state.max_age_s / 3600.0));
  out.push_back(fmt::format("state.rig_id = {}",
                            c.state.rig_id.empty() ? "(a hash of the rig's configuration)" : c.state.rig_id));
  const CalibrationConfig& cal = c.calibration;
  out.push_back(fmt::format("calibration.encoders.duration_s = {:.4g} s", cal.duration_s));
  out.push_back(fmt::format("calibration.encoders.rate_dps = {:.4g} deg/s", cal.rate / kDeg));
  out.push_back(fmt::format("calibration.encoders.harmonics = {}", cal.harmonics));
  out.push_back(fmt::format("calibration.encoders.trend_degree = {}", cal.trend_degree));
  out.push_back(fmt::format("calibration.encoders.rate_tolerance = {:.3g} (fraction of the rate)", cal.rate_tolerance));
  return out;
}

}  // namespace twinspin::daemon
