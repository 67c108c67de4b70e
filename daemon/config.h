// The daemon's configuration: one YAML file (config/sim.yaml, config/twinspin.yaml),
// every key checked (unknown key, wrong type, out of range -> ConfigError naming file,
// line and key). The estimator's options are the `estimator:` section, read by the same
// loader as config/estimator.yaml (config/estimator_config.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "config/estimator_config.h"  // ConfigError
#include "config/table_law.h"
#include "daemon/bus/domains.h"
#include "daemon/command_guard.h"
#include "daemon/gnss_intake.h"
#include "daemon/gpsd_fix.h"
#include "daemon/rig_config.h"
#include "fusion/twin_estimator.h"
#include "fusion/units.h"
#include "sensors/sim/gnss_simulator.h"
#include "sensors/sim/sim_options.h"

namespace twinspin::daemon {

using config::ConfigError;

/// kHardware: the rig's drivers; kEmulated: the same drivers over the emulated rig
/// (daemon/rig_backend.h), driven by the simulator's motion (sim:).
enum class SensorBackendKind { kSim, kReplay, kHardware, kEmulated };
enum class MotorBackendKind { kSim, kNone, kHardware, kEmulated };
/// gnss.source: where the GNSS fixes come from (only that source's fixes are used).
enum class GnssSourceKind { kNone, kSim, kBus, kGpsd };

/// gnss: the source of the fixes; without the key, sim with the simulator, else bus.
struct GnssConfig {
  GnssSourceKind source = GnssSourceKind::kSim;
  GpsdOptions gpsd;  // gnss.gpsd (daemon/gpsd_fix.h)
};

/// A window in which the simulator reports one IMU as missing (degraded-mode tests).
struct ImuDropout {
  char imu = 'a';         // 'a' or 'b'
  double from = 0.0;      // s, sample time
  double duration = 0.0;  // s
};

struct SimConfig {
  sim::SimOptions options;  // duration, rate, profile, errors, seed; its table laws are DaemonConfig::tables
  /// 1 = real time, 0 = virtual clock as fast as the filter goes (no sample is dropped;
  /// the result equals a real-time run), k > 0 = k times real time.
  double time_scale = 1.0;
  std::vector<ImuDropout> dropouts;
  /// The simulated GNSS receiver (sim.gnss_*; rate 0 = none): its fixes go with the
  /// samples to the fusion thread, on the sample time (deterministic on a virtual clock).
  sim::GnssOptions gnss;
  /// sim.rig and the single values over it (MODEL.md §11): into options after the walk,
  /// so the keys' order does not matter.
  sim::RigErrorSettings rig_errors;
};

struct ReplayConfig {
  std::string file;         // *.samples.csv
  double time_scale = 0.0;  // as SimConfig::time_scale
};

struct PublishConfig {
  double attitude_hz = 100.0;
  double estimates_hz = 10.0;
  double health_hz = 1.0;
  bool samples = true;  // every synchronised sample on <prefix>samples
  /// The sensors start once the data writers have this many matched readers in all (0: at
  /// once), so subscribers started before the daemon see the run from its first sample
  /// (a replay or a simulated run watched or recorded from the start).
  int start_after_readers = 0;
  /// ros: sensor_msgs/msg/Imu on rt/<dds.topic_prefix>imu of the data domain, for ROS 2
  /// (daemon/bus/ros_imu.h, docs/ros.md).
  struct Ros {
    bool enabled = true;
    double imu_hz = 100.0;
    std::string frame_id = "imu_link";
    bool diagnostics = true;  // diagnostic_msgs/msg/DiagnosticArray on rt/diagnostics from each Health
  } ros;
};

/// dds: domain ids, topic prefix, transport, security (daemon/bus/domains.h). The security
/// files' paths are absolute once loaded: relative ones resolve against dds.security.dir,
/// which resolves against the config file's directory.
using DdsConfig = bus::BusOptions;

struct LoggingConfig {
  std::string level = "info";  // trace, debug, info, warn, error
  std::string file;            // "" = stderr (journald under systemd)
};

/// state: the persisted learned state (daemon/learned_state.h).
struct StateConfig {
  bool enabled = true;
  std::string file;                    // "" = $STATE_DIRECTORY/learned.yaml, else /var/lib/twinspin/learned.yaml
  double save_interval_s = 600.0;      // s of sample time between saves (and one at shutdown)
  double max_age_s = 7.0 * 24 * 3600;  // an older file is ignored
  std::string rig_id;                  // "" = a hash of the rig's configuration
};

/// calibration.encoders: the encoder calibration run (daemon/encoder_calibration_run.h).
struct CalibrationConfig {
  double duration_s = 600.0;
  double rate = 36.0 * kDeg;  // rad/s, both tables
  int harmonics = 4;
  int trend_degree = 6;
  double rate_tolerance = 0.1;  // fraction of the rate
};

struct DaemonConfig {
  std::string source = "(defaults)";  // the file it came from
  bool source_is_file = false;        // false: built-in text (SIGHUP cannot re-read it)
  SensorBackendKind sensors = SensorBackendKind::kSim;
  MotorBackendKind motor = MotorBackendKind::kSim;
  config::TableLaws tables;  // tables.a, tables.b: the laws the motor drives and the simulator turns by
  SimConfig sim;
  ReplayConfig replay;
  RigConfig rig;            // rig: (hardware and emulated backends)
  EmulatedConfig emulated;  // emulated:
  EstimatorOptions estimator;
  PublishConfig publish;
  DdsConfig dds;
  LoggingConfig logging;
  std::size_t sample_queue = 1024;  // sensor -> fusion queue capacity, samples
  std::size_t bank_threads = 1;     // threads stepping the grid bank's filters, the fusion thread's included
  double watchdog_stall_s = 2.0;    // a thread without progress this long stops WATCHDOG=1
  double motor_rate_hz = 50.0;      // motor thread loop rate
  double gnss_timeout_s = 2.0;      // a fix older than this does not count as "receiving fixes"
  double still_rate_dps = 0.5;      // alignment is refused above this body rate
  StateConfig state;
  CalibrationConfig calibration;
  CommandLimits commands;  // commands: rate limit and remembered replies (command_guard.h)
  GnssLimits gnss_input;   // gnss_input: bounds on fixes (gnss_intake.h)
  GnssConfig gnss;
};

std::string_view gnss_source_name(GnssSourceKind k);
/// GNSS_SOURCE_* of the bus types.
std::uint8_t gnss_source_code(GnssSourceKind k);

/// The configuration from a YAML text; `file` names it in messages; relative paths of
/// dds.security resolve against `base_dir` ("" = the current directory).
DaemonConfig parse_daemon_config(const std::string& yaml_text, const std::string& file,
                                 const std::string& base_dir = "");
/// The configuration from a file (ConfigError when it cannot be read or is wrong);
/// relative paths resolve against the file's directory.
DaemonConfig load_daemon_config(const std::string& path);
/// The embedded config/sim.yaml; its relative paths resolve against the config/ directory
/// of the source tree it was built from.
DaemonConfig embedded_daemon_config();

/// Every resolved value with its unit, one "key = value unit" line each.
std::vector<std::string> describe(const DaemonConfig& c);

}  // namespace twinspin::daemon
