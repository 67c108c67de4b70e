// twinspinctl: switch twinspind's mode, run an encoder calibration, show its status, echo
// its topics, monitor it.
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <unistd.h>

#include "common/guarded_main.h"
#include "daemon/bus/domains.h"
#include "daemon/bus/json.h"
#include "daemon/client/command_client.h"
#include "daemon/client/text.h"
#include "daemon/config.h"
#include "fusion/units.h"
#include "tools/ctl/monitor_view.h"
#include "tools/ctl/record.h"

using namespace twinspin;
using namespace twinspin::client;  // the text formatters

namespace {

constexpr int kExitDone = 0;
constexpr int kExitRefused = 1;
constexpr int kExitNoDaemon = 2;
constexpr int kExitUsage = 3;

// NOLINTNEXTLINE(cppcoreguidelines-avoid-non-const-global-variables): set by the signal handler
std::atomic<bool> g_stop{false};
extern "C" void on_signal(int /*unused*/) { g_stop.store(true); }

using Clock = std::chrono::steady_clock;

bool expired(Clock::time_point deadline) { return Clock::now() >= deadline; }
Clock::time_point after(double s) {
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

/// Waits for samples on `reader` and hands each to fn until fn returns false, the
/// deadline for the first sample passes (false), a signal arrives or `until` passes.
template <class T, class F>
bool receive(bus::Reader<T>& reader, const bus::Participant& p, double first_timeout_s, F&& fn,
             std::optional<Clock::time_point> until = std::nullopt) {
  bus::WaitSet ws(p);
  ws.attach(reader);
  const auto first_deadline = after(first_timeout_s);
  bool got = false, more = true;
  while (more && !g_stop.load()) {
    ws.wait(DDS_MSECS(100));
    reader.take([&](const T& m) {
      got = true;
      if (more) more = fn(m);
    });
    if (!got && expired(first_deadline)) return false;
    if (until && expired(*until)) break;
  }
  return true;
}

/// The data domain, on the transport the config asks for (never blocking on RouDi).
std::unique_ptr<bus::DataDomain> open_data(const bus::BusOptions& o) {
  const bus::TransportDecision t = bus::decide_transport(o.transport);
  return std::make_unique<bus::DataDomain>(o, t.shared_memory);
}

template <class T>
int echo_topic(const bus::BusOptions& o, const bus::Topic bus::DataDomain::*topic, bool json, long count,
               double timeout_s, std::string (*text)(const T&)) {
  auto data = open_data(o);
  bus::Reader<T> reader(data->participant(), (*data).*topic, bus::kStreamRecordQos);
  long n = 0;
  const bool got = receive(reader, data->participant(), timeout_s, [&](const T& m) {
    std::printf("%s\n", json ? bus::to_json(m).c_str() : text(m).c_str());
    std::fflush(stdout);
    return count <= 0 || ++n < count;
  });
  if (!got) {
    std::fprintf(stderr, "twinspinctl: nothing on %s (domain %d) within %.3g s: is twinspind running?\n",
                 reader.topic_name().c_str(), o.domain_id, timeout_s);
    return kExitNoDaemon;
  }
  return kExitDone;
}

/// A command's arguments (CLI units).
struct CommandArgs {
  std::string name;
  std::optional<double> heading_deg;
  double duration_s = 0.0;  // 0: the daemon's default
  double rate_dps = 0.0;    // 0: the daemon's default
};

int send_command(const bus::BusOptions& o, const CommandArgs& args, double timeout_s) {
  client::Command c;
  c.name = args.name;
  if (args.heading_deg) c.heading = *args.heading_deg * kDeg;
  c.duration_s = args.duration_s;
  c.table_rate = args.rate_dps * kDeg;
  const client::Reply r = client::send_command(o, c, timeout_s, [] { return g_stop.load(); });
  const std::string mode(bus::mode_text(r.mode));
  switch (r.outcome) {
    case client::Reply::Outcome::kAccepted:
      std::printf("accepted: %s (mode %s)\n", r.reason.c_str(), mode.c_str());
      return kExitDone;
    case client::Reply::Outcome::kRefused:
      std::fprintf(stderr, "refused: %s (mode %s)\n", r.reason.c_str(), mode.c_str());
      return kExitRefused;
    case client::Reply::Outcome::kUnreadableIdentity:
      for (const auto& line : r.problems) std::fprintf(stderr, "twinspinctl: %s\n", line.c_str());
      return kExitUsage;
    case client::Reply::Outcome::kNoDaemon:
      std::fprintf(stderr, "twinspinctl: no twinspind on command domain %d (topic %s) within %.3g s\n",
                   o.command_domain_id, r.topic.c_str(), timeout_s);
      return kExitNoDaemon;
    case client::Reply::Outcome::kNoReply: break;
  }
  std::fprintf(stderr, "twinspinctl: no reply to %s within %.3g s\n", args.name.c_str(), timeout_s);
  return kExitNoDaemon;
}

using ctl::Latest;

/// Collects the newest messages until `done(latest)` or the deadline; false when no Health came.
bool collect(const bus::BusOptions& o, Latest& latest, Clock::time_point deadline,
             const std::function<bool(const Latest&)>& on_update) {
  auto data = open_data(o);
  const bus::Participant& p = data->participant();
  bus::Reader<twinspin_bus_Attitude> att(p, data->attitude, bus::kStreamQos);
  bus::Reader<twinspin_bus_ErrorEstimates> est(p, data->estimates, bus::kStreamQos);
  bus::Reader<twinspin_bus_Health> health(p, data->health, bus::kStreamQos);
  const auto via = [](const bus::ReaderBase& r) {
    return fmt::format("{}: {}", r.topic_name(), r.shared_memory() ? "shm" : "udp");
  };
  latest.transports = fmt::format("data domain {} over {}; readers {}, {}, {}", o.domain_id,
                                  data->shared_memory() ? "shared memory" : "UDP", via(att), via(est), via(health));
  bus::WaitSet ws(p);
  ws.attach(att);
  ws.attach(est);
  ws.attach(health);
  while (!g_stop.load() && !expired(deadline)) {
    ws.wait(DDS_MSECS(100));
    att.take([&](const twinspin_bus_Attitude& m) { latest.attitude = m; });
    est.take([&](const twinspin_bus_ErrorEstimates& m) { latest.estimates = m; });
    health.take([&](const twinspin_bus_Health& m) { latest.health = m; });
    if (!on_update(latest)) break;
  }
  return latest.health.has_value();
}

void print_view(const Latest& l) {
  if (l.attitude) std::printf("attitude   %s\n", attitude_text(*l.attitude).c_str());
  if (l.estimates) std::printf("estimates  %s\n", estimates_text(*l.estimates).c_str());
  if (l.health) {
    std::printf("backend    %s\n", backend_text(*l.health).c_str());
    std::printf("health     %s\n", health_text(*l.health).c_str());
    std::printf("alignment  %s\n", alignment_text(l.health->alignment).c_str());
    std::printf("calibrate  %s\n", calibration_text(l.health->calibration).c_str());
    std::printf("state      %s\n", state_text(l.health->state).c_str());
    std::printf("gnss       %s\n", gnss_text(l.health->gnss).c_str());
    std::printf("estimator  %s\n", estimator_text(l.health->estimator).c_str());
  }
}

/// calibrate encoders: the command, and with `wait` the Health until the run ends
/// (progress printed every 10 %): 0 done, 1 refused or failed, 2 no daemon or no Health.
int calibrate_encoders(const bus::BusOptions& o, const CommandArgs& args, bool wait, double timeout_s) {
  // The Health reader first, so nothing published after the command is missed.
  auto data = open_data(o);
  bus::Reader<twinspin_bus_Health> health(data->participant(), data->health, bus::kStreamQos);
  const int sent = send_command(o, args, timeout_s);
  if (sent != kExitDone || !wait) return sent;
  int result = -1;
  int last_decile = -1;
  bool seen_running = false;
  auto on_health = [&](const twinspin_bus_Health& h) {
    const twinspin_bus_CalibrationHealth& c = h.calibration;
    if (result >= 0) return;
    if (c.state == twinspin_bus_CALIBRATION_RUNNING) {
      seen_running = true;
      const int decile = static_cast<int>(std::floor(10.0 * c.progress));
      if (decile != last_decile) {
        std::printf("%s\n", calibration_text(c).c_str());
        std::fflush(stdout);
        last_decile = decile;
      }
    } else if (c.state == twinspin_bus_CALIBRATION_DONE) {
      std::printf("%s\n", calibration_text(c).c_str());
      result = kExitDone;
    } else if (c.state == twinspin_bus_CALIBRATION_FAILED) {
      std::fprintf(stderr, "%s\n", calibration_text(c).c_str());
      result = kExitRefused;
    } else if (seen_running) {
      std::fprintf(stderr, "twinspinctl: the calibration ended without a result (%s)\n", calibration_text(c).c_str());
      result = kExitRefused;
    }
  };
  // Until the end; a gap of --timeout without Health means the daemon is gone.
  bus::WaitSet ws(data->participant());
  ws.attach(health);
  auto last_health = Clock::now();
  bool got = true;
  while (result < 0 && !g_stop.load()) {
    ws.wait(DDS_MSECS(100));
    health.take([&](const twinspin_bus_Health& h) {
      last_health = Clock::now();
      on_health(h);
    });
    if (std::chrono::duration<double>(Clock::now() - last_health).count() > timeout_s) {
      got = false;
      break;
    }
  }
  if (!got || result < 0) {
    std::fprintf(stderr,
                 "twinspinctl: no Health for %.3g s on domain %d before the calibration ended (is twinspind "
                 "running?)\n",
                 timeout_s, o.domain_id);
    return kExitNoDaemon;
  }
  return result;
}

int status(const bus::BusOptions& o, double timeout_s) {
  Latest l;
  const bool got =
      collect(o, l, after(timeout_s), [](const Latest& x) { return !(x.health && x.attitude && x.estimates); });
  if (!got) {
    std::fprintf(stderr, "twinspinctl: no Health on domain %d within %.3g s: is twinspind running?\n", o.domain_id,
                 timeout_s);
    return kExitNoDaemon;
  }
  print_view(l);
  std::printf("bus        %s\n", l.transports.c_str());
  return kExitDone;
}

/// The live view: on a terminal the block is redrawn in place twice a second; elsewhere one
/// plain line a second.
int monitor(const bus::BusOptions& o, double duration_s, double timeout_s) {
  Latest l;
  const bool tty = isatty(STDOUT_FILENO) != 0;
  const auto period = std::chrono::milliseconds(tty ? 500 : 1000);
  auto last_draw = Clock::now() - period;
  const auto first_deadline = after(timeout_s);
  if (tty) std::printf("\033[2J");
  const bool got = collect(o, l, duration_s > 0 ? after(duration_s) : Clock::time_point::max(), [&](const Latest& x) {
    if (!x.health && expired(first_deadline)) return false;
    if (!x.health || Clock::now() - last_draw < period) return true;
    last_draw = Clock::now();
    const std::string view = tty ? ctl::monitor_screen({o.domain_id, o.topic_prefix}, x) : ctl::monitor_line(x) + "\n";
    std::fputs(view.c_str(), stdout);
    std::fflush(stdout);
    return true;
  });
  if (!got) {
    std::fprintf(stderr, "twinspinctl: no Health on domain %d within %.3g s: is twinspind running?\n", o.domain_id,
                 timeout_s);
    return kExitNoDaemon;
  }
  return kExitDone;
}

int run(int argc, char** argv) {
  CLI::App app{
      "twinspinctl: control and watch twinspind over DDS.\n"
      "  mode alignment [--heading-deg DEG] | autonomous | gnss-aided   switch the mode\n"
      "  calibrate encoders [--duration-s S] [--rate-dps R] [--wait]   encoder calibration run (vehicle still)\n"
      "  calibrate cancel                                              end a running calibration\n"
      "  status                                                       mode, health, main estimates\n"
      "  echo attitude|estimates|health|samples [--json] [--count N]  print a topic\n"
      "  monitor [--duration S]                                       live view (redrawn on a terminal,\n"
      "                                                               one line a second elsewhere)\n"
      "  record -o PREFIX [--duration S]                              write PREFIX.samples.csv and PREFIX.gnss.csv\n"
      "Angles are printed in degrees, biases in deg/h; --json prints SI units (rad, rad/s, s).\n"
      "Commands go over DDS Security with twinspinctl's identity (dds.security.ctl_* of the config).\n"
      "Exit codes: 0 done, 1 refused (reason printed; record: samples lost, or none published), 2 no daemon\n"
      "within --timeout, 3 bad arguments or config (an unreadable security file; record: files not writable).",
      "twinspinctl"};
  std::string config_path;
  double timeout_s = 5.0;
  app.add_option("--config", config_path, "twinspind's YAML config (its dds: section); default the embedded one")
      ->check(CLI::ExistingFile);
  app.add_option("--timeout", timeout_s, "seconds to wait for the daemon (default 5)")->check(CLI::PositiveNumber);
  app.require_subcommand(1);

  auto* mode = app.add_subcommand("mode", "switch the mode; exit 1 when refused (the reason is printed)");
  mode->require_subcommand(1);
  std::optional<double> heading_deg;
  auto* align = mode->add_subcommand(
      "alignment", "re-align: level again (still vehicle) keeping what the filter has learnt, with the given heading");
  align->add_option("--heading-deg", heading_deg,
                    "heading, degrees from North towards East (default: keep the current one)");
  auto* autonomous = mode->add_subcommand(
      "autonomous",
      "autonomous: ends the alignment now (refused with the reason, e.g. vehicle moving), or leaves gnss_aided");
  auto* gnss = mode->add_subcommand("gnss-aided", "GNSS-aided: the fixes are fused (refused until GNSS fixes arrive)");

  auto* calibrate = app.add_subcommand("calibrate", "calibration runs; exit 1 when refused or failed");
  calibrate->require_subcommand(1);
  CommandArgs cal_args{"calibrate.encoders", std::nullopt, 0.0, 0.0};
  bool wait = false;
  auto* encoders = calibrate->add_subcommand(
      "encoders", "encoder harmonic error (MODEL.md §9): both tables at a constant rate, vehicle still");
  encoders->add_option("--duration-s", cal_args.duration_s, "run length, s (default: the daemon's config)")
      ->check(CLI::Range(10.0, 7200.0));
  encoders->add_option("--rate-dps", cal_args.rate_dps, "table rate, deg/s (default: the daemon's config)")
      ->check(CLI::Range(-360.0, 360.0));
  encoders->add_flag(
      "--wait", wait,
      "wait for the end, printing the progress: exit 0 done, 1 failed (--timeout: longest gap in Health)");

  auto* cancel = calibrate->add_subcommand("cancel", "end a running calibration; the old tables stay");

  auto* status_cmd = app.add_subcommand("status", "print the mode, health and main estimates once");
  auto* echo = app.add_subcommand("echo", "print a topic's messages");
  std::string topic;
  bool json = false;
  long count = 0;
  echo->add_option("topic", topic, "attitude | estimates | health | samples")
      ->required()
      ->check(CLI::IsMember({"attitude", "estimates", "health", "samples"}));
  echo->add_flag("--json", json, "one JSON object per line (SI units)");
  echo->add_option("--count", count, "stop after N messages (default: until Ctrl-C)");
  auto* monitor_cmd = app.add_subcommand("monitor", "live view of attitude, mode, health and estimates");
  double duration_s = 0.0;
  monitor_cmd->add_option("--duration", duration_s, "seconds to run (default: until Ctrl-C)");
  auto* record_cmd = app.add_subcommand(
      "record",
      "write the daemon's samples and GNSS fixes to PREFIX.samples.csv and PREFIX.gnss.csv (DATA-FORMATS.md), "
      "for twinspin-replay; needs publish.samples: true (the shipped configs); lost samples are counted from the "
      "sequence numbers (exit 1 when any)");
  ctl::RecordOptions rec;
  record_cmd->add_option("-o,--output", rec.prefix, "file prefix (PREFIX.samples.csv, PREFIX.gnss.csv)")->required();
  record_cmd
      ->add_option("--duration", rec.duration_s,
                   "seconds of sample time to record (default: until Ctrl-C or the daemon's data ends)")
      ->check(CLI::NonNegativeNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitDone : kExitUsage;
  }

  bus::BusOptions o;
  try {
    o = (config_path.empty() ? daemon::embedded_daemon_config() : daemon::load_daemon_config(config_path)).dds;
  } catch (const daemon::ConfigError& e) {
    std::fprintf(stderr, "twinspinctl: %s\n", e.what());
    return kExitUsage;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    if (*align) return send_command(o, {"mode.alignment", heading_deg}, timeout_s);
    if (*autonomous) return send_command(o, {"mode.autonomous", std::nullopt}, timeout_s);
    if (*gnss) return send_command(o, {"mode.gnss_aided", std::nullopt}, timeout_s);
    if (*encoders) {
      if (cal_args.rate_dps != 0.0 && std::abs(cal_args.rate_dps) < 1.0) {
        std::fprintf(stderr, "twinspinctl: --rate-dps must be 1..360 deg/s in magnitude, got %g\n", cal_args.rate_dps);
        return kExitUsage;
      }
      return calibrate_encoders(o, cal_args, wait, timeout_s);
    }
    if (*cancel) return send_command(o, {"calibrate.cancel", std::nullopt}, timeout_s);
    if (*status_cmd) return status(o, timeout_s);
    if (*monitor_cmd) return monitor(o, duration_s, timeout_s);
    if (*record_cmd) {
      rec.timeout_s = timeout_s;
      rec.progress = isatty(STDERR_FILENO) != 0;
      return ctl::record(o, rec, g_stop);
    }
    if (topic == "attitude")
      return echo_topic<twinspin_bus_Attitude>(o, &bus::DataDomain::attitude, json, count, timeout_s, attitude_text);
    if (topic == "estimates") {
      return echo_topic<twinspin_bus_ErrorEstimates>(o, &bus::DataDomain::estimates, json, count, timeout_s,
                                                     estimates_text);
    }
    if (topic == "health")
      return echo_topic<twinspin_bus_Health>(o, &bus::DataDomain::health, json, count, timeout_s, health_text);
    return echo_topic<twinspin_bus_SyncedSample>(o, &bus::DataDomain::samples, json, count, timeout_s, sample_text);
  } catch (const bus::DdsError& e) {
    std::fprintf(stderr, "twinspinctl: %s\n", e.what());
    return kExitNoDaemon;
  }
}

}  // namespace

int main(int argc, char** argv) { return twinspin::guarded_main("twinspinctl", run, argc, argv); }
