#include "daemon/service.h"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include <fmt/format.h>

#include "daemon/bus/domains.h"
#include "daemon/fusion_thread.h"
#include "daemon/gpsd_client.h"
#include "daemon/learned_state.h"
#include "daemon/logging.h"
#include "daemon/motor_thread.h"
#include "daemon/notify.h"
#include "daemon/open_rig.h"
#include "daemon/replay_backend.h"
#include "daemon/sensor_thread.h"
#include "daemon/sim_backend.h"

namespace twinspin::daemon {

namespace {

// NOLINTNEXTLINE(cppcoreguidelines-avoid-non-const-global-variables): for the signal handler
Signals* g_signals = nullptr;

extern "C" void on_signal(int sig, siginfo_t* info, void* /*context*/) {
  if (g_signals == nullptr) return;
  if (sig == SIGHUP) {
    g_signals->hangup.store(true);
  } else {
    g_signals->sender.store(info != nullptr ? info->si_pid : 0);
    g_signals->terminate.store(sig);
  }
}

/// The command name of a process ("" when it is gone).
std::string process_name(int pid) {
  if (pid <= 0) return "";
  std::ifstream in(fmt::format("/proc/{}/comm", pid));
  std::string name;
  std::getline(in, name);
  return name;
}

/// Whether a termination came from RouDi going away (it SIGTERMs its clients when it stops).
bool from_roudi(int sender) { return process_name(sender) == "iox-roudi"; }

struct Backends {
  std::unique_ptr<SensorBackend> sensors;
  std::unique_ptr<MotorBackend> motor;
};

Backends make_backends(const DaemonConfig& c, Logging& logging) {
  Backends b;
  if (c.sensors == SensorBackendKind::kHardware || c.sensors == SensorBackendKind::kEmulated) {
    const std::shared_ptr<RigHardware> hw = open_rig(c, logging.get("rig"));
    b.sensors = std::make_unique<RigSensors>(hw);
    if (c.motor == MotorBackendKind::kNone) {
      b.motor = std::make_unique<NoMotor>();
    } else {
      b.motor = std::make_unique<RigMotor>(hw);
    }
    return b;
  }
  std::shared_ptr<SimRig> rig;
  if (c.sensors == SensorBackendKind::kSim) {
    rig = std::make_shared<SimRig>(c.sim);
    b.sensors = std::make_unique<SimSensors>(rig);
  } else {
    b.sensors = std::make_unique<ReplaySensors>(c.replay);
  }
  if (c.motor == MotorBackendKind::kSim && rig) {
    b.motor = std::make_unique<SimMotor>(rig);
  } else {
    b.motor = std::make_unique<NoMotor>();
  }
  return b;
}

/// SIGHUP: the logging section of the config file again (the embedded config has no file:
/// the log is reopened with the same settings).
void reload_logging(const DaemonConfig& config, Logging& logging, spdlog::logger& log) {
  LoggingConfig next = config.logging;
  try {
    if (config.source_is_file) next = load_daemon_config(config.source).logging;
    logging.reopen(next);
  } catch (const std::exception& e) {
    log.error("SIGHUP: {}; logging unchanged", e.what());
    return;
  }
  log.info("SIGHUP: log reopened, level {}", next.level);
}

std::string status_text(Mode m, bool shm) {
  return fmt::format("mode {}, bus {}", mode_name(m), shm ? "shared memory" : "UDP");
}

}  // namespace

void install_signal_handlers(Signals& signals) {
  g_signals = &signals;
  struct sigaction sa {};
  sa.sa_sigaction = on_signal;
  sa.sa_flags = SA_SIGINFO;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGHUP, &sa, nullptr);
}

int run_service(const DaemonConfig& config, Signals& signals) {
  std::optional<Logging> opened;
  try {
    opened.emplace(config.logging);
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "twinspind: %s\n", e.what());
    return 2;
  }
  Logging& logging = *opened;
  auto log = logging.get("main");
  auto bus_log = logging.get("bus");
  log->info("twinspind starting; logging to {}", logging.destination());
  for (const auto& line : describe(config)) log->info("  {}", line);

  int exit_code = 0;
  try {
    const bus::TransportDecision transport = bus::decide_transport(config.dds.transport);
    if (!transport.warning.empty()) bus_log->warn("{}", transport.warning);
    const bus::DataDomain data(config.dds, transport.shared_memory);
    const bus::CommandDomain commands(config.dds, config.dds.security.daemon);

    // The learned state of the last run as the filters' prior (ignored with a warning when
    // it is not valid); the saver writes it periodically and at shutdown.
    std::string why_off;
    const std::string state_file = state_path(config.state, std::getenv("STATE_DIRECTORY"), why_off);
    PriorStatus prior;
    const EstimatorOptions estimator = startup_options(config, state_file, unix_now_s(), prior);
    auto state_log = logging.get("state");
    if (state_file.empty()) {
      state_log->warn("not persisted: {}", why_off);
    } else if (prior.code == twinspin_bus_PRIOR_LOADED) {
      state_log->info("prior {}", prior.text);
    } else if (prior.code == twinspin_bus_PRIOR_NO_FILE) {
      state_log->info("{}; the filters start from Table 1", prior.text);
    } else {
      state_log->warn("prior ignored: {}; the filters start from Table 1", prior.text);
    }
    std::unique_ptr<StateSaver> saver;
    if (!state_file.empty()) saver = std::make_unique<StateSaver>(state_file, rig_id(config), state_log);

    Backends backends = make_backends(config, logging);
    log->info("sensors: {}; motors: {}", backends.sensors->describe(), backends.motor->describe());
    SampleQueue queue(config.sample_queue);
    Wakeup wakeup;
    MotorThread motor(*backends.motor, config.tables.a, config.tables.b, config.motor_rate_hz, logging.get("motor"));
    std::unique_ptr<GpsdClient> gpsd;
    if (config.gnss.source == GnssSourceKind::kGpsd)
      gpsd = std::make_unique<GpsdClient>(config.gnss.gpsd, logging.get("gnss"));
    log->info("gnss: source {}", gnss_source_name(config.gnss.source));
    FusionThread fusion({config, estimator, prior, saver.get(), data, commands, queue, wakeup, *backends.sensors, motor,
                         gpsd.get(), logging.get("fusion")});
    SensorThread sensors(*backends.sensors, queue, wakeup, &fusion, logging.get("sensor"));
    bus_log->info("data domain {} ({}): {}", config.dds.domain_id, transport.shared_memory ? "shared memory" : "UDP",
                  fusion.outputs().transports());
    bus_log->info("command domain {} (UDP only, {}): {}: {}, {}: {}, {}: {} (reader)", config.dds.command_domain_id,
                  config.dds.security.enabled ? "DDS Security: authenticated, access-controlled, encrypted"
                                              : "NOT secured: dds.security.enabled is false",
                  commands.names.command, fusion.command_reader_shm() ? "shm" : "udp", commands.names.reply,
                  fusion.reply_writer_shm() ? "shm" : "udp", commands.names.gnss,
                  fusion.gnss_reader_shm() ? "shm" : "udp");
    if (!config.dds.security.enabled)
      bus_log->warn("dds.security.enabled is false: any local process can command twinspind and feed it GNSS fixes");

    motor.start();
    fusion.start();
    if (gpsd) gpsd->start();
    if (const int n = config.publish.start_after_readers; n > 0) {
      log->info("waiting for {} reader(s) of the data topics before the sensors start (publish.start_after_readers)",
                n);
      while (fusion.outputs().readers() < static_cast<std::uint32_t>(n) && signals.terminate.load() == 0)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      log->info("{} reader(s) matched: the sensors start", fusion.outputs().readers());
    }
    sensors.start();

    const double stall_s = config.watchdog_stall_s;
    const double wd_interval = notify::watchdog_interval_s();
    bool ready = false;
    Mode last_mode = Mode::kAlignment;
    bool was_progressing = true;
    auto last_watchdog = std::chrono::steady_clock::now() - std::chrono::hours(1);
    auto last_roudi_check = std::chrono::steady_clock::now();
    while (signals.terminate.load() == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      if (transport.shared_memory && std::chrono::steady_clock::now() - last_roudi_check > std::chrono::seconds(1)) {
        last_roudi_check = std::chrono::steady_clock::now();
        if (!bus::roudi_running()) {  // died without a word (SIGKILL): its socket refuses
          bus_log->error(
              "RouDi is gone (no answer on {}): the shared-memory bus is down; exiting with status {} "
              "so that twinspind is restarted",
              bus::kRoudiSocket, kExitBusLost);
          exit_code = kExitBusLost;
          break;
        }
      }
      if (signals.hangup.exchange(false)) {
        reload_logging(config, logging, *log);
      }
      if (!ready && fusion.running()) {
        ready = true;
        notify::ready(status_text(fusion.mode(), transport.shared_memory));
        log->info("ready: sensors and filter running");
      }
      if (const Mode m = fusion.mode(); ready && m != last_mode) {
        notify::status(status_text(m, transport.shared_memory));
        log->info("mode {}", mode_name(m));
        last_mode = m;
      }
      const bool progressing = motor.heartbeat().age_s() < stall_s && fusion.heartbeat().age_s() < stall_s &&
                               (sensors.finished() || sensors.heartbeat().age_s() < stall_s) &&
                               (!gpsd || gpsd->heartbeat().age_s() < stall_s);
      const auto now = std::chrono::steady_clock::now();
      if (ready && progressing && wd_interval > 0 &&
          std::chrono::duration<double>(now - last_watchdog).count() >= wd_interval / 4) {
        notify::watchdog();
        last_watchdog = now;
      }
      if (ready && progressing != was_progressing) {
        if (progressing) {
          log->info("all threads progress again: WATCHDOG=1 resumed");
        } else {
          log->warn(
              "a thread makes no progress (sensor {:.1f} s, motor {:.1f} s, fusion {:.1f} s): WATCHDOG=1 withheld",
              sensors.heartbeat().age_s(), motor.heartbeat().age_s(), fusion.heartbeat().age_s());
        }
        was_progressing = progressing;
      }
      if (fusion.failed()) {
        exit_code = 1;
        break;
      }
      if (sensors.finished()) {
        exit_code = sensors.failed() ? 1 : 0;
        log->info("the sensor backend {}: shutting down", sensors.failed() ? "failed" : "has no more data");
        break;
      }
    }
    if (const int sig = signals.terminate.load(); sig != 0) {
      const int sender = signals.sender.load();
      if (transport.shared_memory && from_roudi(sender)) {
        bus_log->error(
            "{} from RouDi (pid {}): the shared-memory bus is going away; exiting with status {} so that "
            "twinspind is restarted",
            strsignal(sig), sender, kExitBusLost);
        exit_code = kExitBusLost;
      } else {
        log->info("{}: shutting down", strsignal(sig));
      }
    }
    notify::stopping();
    if (motor.stop_tables(1.0)) {
      logging.get("motor")->info("tables stopped");
    } else if (sensors.finished()) {
      logging.get("motor")->info("tables stop requested (the sensor data has ended; no confirmation possible)");
    } else {
      logging.get("motor")->error("tables stop NOT confirmed within 1 s");
    }
    sensors.stop();
    if (gpsd) gpsd->stop();
    fusion.stop();
    motor.stop();
    log->info("closing DDS");
  } catch (const std::exception& e) {
    log->error("{}", e.what());
    exit_code = 1;
  }
  log->info("twinspind stopped (exit {})", exit_code);
  spdlog::shutdown();
  return exit_code;
}

}  // namespace twinspin::daemon
