// bench_daemon: twinspind as a separate process on the simulator in real time.
//  1. latency from the sample's CLOCK_MONOTONIC time stamp to this (subscriber) process,
//     p50/p99/max of Attitude at 100 Hz, over shared memory (RouDi started here if none
//     runs) and over UDP loopback; beside it, in the same run, DDS alone: another process
//     writes the same payload (Attitude, stamped at the write) at 100 Hz on a topic of its
//     own, so the daemon's share of the latency is the difference. The baseline's payload
//     also carries the time its write was due (t): from it, the latency including the
//     writer's own wake-up from its sleep, as a sensor sample's stamp includes the sensor
//     thread's; and how many samples the daemon's sensor thread published itself;
//  2. the daemon's CPU (share of one core) and RSS at 500 Hz sensors, 100 Hz attitude.
// Usage: bench_daemon [--seconds S] (default 20 per run) [--daemon PATH] [--latency-only].
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <sys/prctl.h>

#include "common/guarded_main.h"
#include "daemon/backends.h"
#include "daemon/bus/domains.h"
#include "daemon/config.h"
#include "tools/lib/child_process.h"

using namespace twinspin;

namespace {

std::string slurp(const std::string& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// config/sim.yaml with the given edits (regex -> replacement), written to `out`. The
/// command domain without DDS Security (no certificates needed: only the data domain is measured).
void write_config(const std::string& out, const std::vector<std::pair<std::string, std::string>>& edits) {
  std::string text = slurp(fmt::format("{}/config/sim.yaml", TWINSPIN_SOURCE_DIR));
  text = std::regex_replace(text, std::regex(R"(enabled: true( +# false: any local process))"), "enabled: false$1");
  for (const auto& [re, rep] : edits)
    text = std::regex_replace(text, std::regex(re), rep, std::regex_constants::format_first_only);
  std::ofstream(out) << text;
}

double cpu_s_of(pid_t pid) {  // utime + stime of a process, s
  std::istringstream in(slurp(fmt::format("/proc/{}/stat", pid)));
  std::string tok;
  std::vector<std::string> f;
  while (in >> tok) f.push_back(tok);
  if (f.size() < 15) return 0.0;
  return (std::stod(f[13]) + std::stod(f[14])) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

double rss_mb_of(pid_t pid) {
  std::smatch m;
  const std::string status = slurp(fmt::format("/proc/{}/status", pid));
  return std::regex_search(status, m, std::regex(R"(VmRSS:\s+(\d+) kB)")) ? std::stod(m[1].str()) / 1024.0 : 0.0;
}

struct Latency {
  std::size_t n = 0;
  double p50_us = 0, p99_us = 0, max_us = 0;
  bool shm = false;
};

Latency percentiles(std::vector<double> us, bool shm) {
  Latency l;
  l.shm = shm;
  l.n = us.size();
  if (us.empty()) return l;
  std::sort(us.begin(), us.end());
  l.p50_us = us[us.size() / 2];
  l.p99_us = us[std::min(us.size() - 1, us.size() * 99 / 100)];
  l.max_us = us.back();
  return l;
}

/// The topic of the DDS-only baseline (next to the daemon's under the same prefix).
std::string baseline_topic(const daemon::DaemonConfig& c) { return c.dds.topic_prefix + "bench_attitude"; }

/// The daemon's attitude and the baseline's, read in one process over the same transport.
struct LatencyPair {
  Latency daemon, dds_only, dds_only_due;
};

LatencyPair measure(const std::string& config, double seconds) {
  const daemon::DaemonConfig c = daemon::load_daemon_config(config);
  const bus::DataDomain data(c.dds, bus::decide_transport(c.dds.transport).shared_memory);
  bus::Reader<twinspin_bus_Attitude> reader(data.participant(), data.attitude, bus::kStreamQos);
  const bus::Topic base_topic(data.participant(), twinspin_bus_Attitude_desc, baseline_topic(c));
  bus::Reader<twinspin_bus_Attitude> base(data.participant(), base_topic, bus::kStreamQos);
  bus::WaitSet ws(data.participant());
  ws.attach(reader);
  ws.attach(base);
  std::vector<double> us, base_us, base_due_us;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    ws.wait(DDS_MSECS(100));
    reader.take([&](const twinspin_bus_Attitude& a) {
      us.push_back(static_cast<double>(daemon::monotonic_ns() - a.stamp_ns) * 1e-3);
    });
    base.take([&](const twinspin_bus_Attitude& a) {
      const auto now = static_cast<double>(daemon::monotonic_ns());
      base_us.push_back((now - static_cast<double>(a.stamp_ns)) * 1e-3);
      base_due_us.push_back((now - a.t * 1e9) * 1e-3);
    });
  }
  return {percentiles(std::move(us), reader.shared_memory()), percentiles(std::move(base_us), base.shared_memory()),
          percentiles(std::move(base_due_us), base.shared_memory())};
}

/// The baseline's writer: an Attitude stamped at the write, at 100 Hz, for `seconds`; t is
/// the CLOCK_MONOTONIC time (s) the write was due. Its sleeps have the daemon's sensor
/// thread's timer slack.
void write_baseline(const std::string& config, double seconds) {
  prctl(PR_SET_TIMERSLACK, 1UL);
  const daemon::DaemonConfig c = daemon::load_daemon_config(config);
  const bus::DataDomain data(c.dds, bus::decide_transport(c.dds.transport).shared_memory);
  const bus::Topic topic(data.participant(), twinspin_bus_Attitude_desc, baseline_topic(c));
  bus::Writer<twinspin_bus_Attitude> writer(data.participant(), topic, bus::kStreamQos);
  twinspin_bus_Attitude a{};
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  auto next = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() < until) {
    next += std::chrono::milliseconds(10);
    std::this_thread::sleep_until(next);
    a.t = static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(next.time_since_epoch()).count()) *
          1e-9;
    a.stamp_ns = daemon::monotonic_ns();
    ++a.seq;
    writer.write(a);
  }
}

/// measure() in a child process, the baseline's writer in another: this process never
/// becomes a RouDi client, so RouDi can stop cleanly at the end (it SIGTERMs its clients
/// and waits for them).
LatencyPair measure_in_child(const std::string& config, double seconds) {
  const pid_t writer = fork();
  if (writer == 0) {
    write_baseline(config, seconds + 2.0);
    std::exit(0);  // exit, not _exit: the DDS and iceoryx runtimes unregister
  }
  int fd[2];
  if (pipe(fd) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    const LatencyPair l = measure(config, seconds);
    if (write(fd[1], &l, sizeof l) != static_cast<ssize_t>(sizeof l)) std::exit(1);
    std::exit(0);
  }
  close(fd[1]);
  LatencyPair l;
  if (read(fd[0], &l, sizeof l) != static_cast<ssize_t>(sizeof l)) l = {};
  close(fd[0]);
  waitpid(pid, nullptr, 0);
  waitpid(writer, nullptr, 0);
  return l;
}

bool wait_ready(const std::string& log) {
  for (int i = 0; i < 500; ++i) {
    if (slurp(log).find("ready: sensors and filter running") != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

int run(int argc, char** argv) {
  CLI::App app{"bench_daemon: latency to a subscriber process (shared memory, UDP) and the daemon's CPU and RSS"};
  double seconds = 20.0;
  std::string daemon_path = TWINSPIN_DAEMON_PATH;
  bool latency_only = false;
  app.add_option("--seconds", seconds, "seconds per measurement (default 20)")->check(CLI::PositiveNumber);
  app.add_option("--daemon", daemon_path, "the twinspind to measure (default: this build's)")->check(CLI::ExistingFile);
  app.add_flag("--latency-only", latency_only, "only the latency rows (no CPU and RSS runs)");
  CLI11_PARSE(app, argc, argv);
  const std::string dir = fmt::format("/tmp/bench_daemon_{}", getpid());
  std::system(fmt::format("mkdir -p '{}'", dir).c_str());

  tools::Child roudi;
  if (!bus::roudi_running()) {
    roudi = tools::Child({"/usr/bin/iox-roudi", "-c", fmt::format("{}/config/roudi.toml", TWINSPIN_SOURCE_DIR)},
                         dir + "/roudi.out", dir + "/roudi.err");
    for (int i = 0; i < 500 && !bus::roudi_running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const std::string domain = fmt::format("domain_id: {}", 100 + getpid() % 50 * 2);
  const std::string command_domain = fmt::format("command_domain_id: {}", 101 + getpid() % 50 * 2);
  std::printf("| measurement | samples | p50 | p99 | max |\n|---|---|---|---|---|\n");
  std::fflush(stdout);  // before the fork()s: the children would print it again on exit
  for (const char* shm : {"auto", "off"}) {
    const std::string config = fmt::format("{}/latency_{}.yaml", dir, shm);
    write_config(config, {{R"(  domain_id: \d+)", "  " + domain},
                          {R"(command_domain_id: \d+)", command_domain},
                          {R"(shared_memory: \w+)", fmt::format("shared_memory: {}", shm)}});
    tools::Child d({daemon_path, "--config", config}, dir + "/d.out", dir + "/d.err");
    if (!wait_ready(dir + "/d.err")) {
      std::fprintf(stderr, "bench_daemon: twinspind did not start:\n%s\n", slurp(dir + "/d.err").c_str());
      return 1;
    }
    const LatencyPair l = measure_in_child(config, seconds);
    const auto row = [](const char* what, const Latency& x) {
      std::printf("| %s, %s | %zu | %.0f us | %.0f us | %.0f us |\n", what, x.shm ? "shared memory" : "UDP loopback",
                  x.n, x.p50_us, x.p99_us, x.max_us);
    };
    row("attitude 100 Hz from twinspind (sample stamp -> subscriber)", l.daemon);
    row("same payload 100 Hz, DDS only (write -> subscriber), same run", l.dds_only);
    row("the same DDS only from the write's due time (with the writer's wake-up)", l.dds_only_due);
    if (l.dds_only.p99_us > 0 && l.dds_only_due.p99_us > 0) {
      std::printf("| daemon p99 / DDS-only p99 (from the write; from its due time) | | | %.2f; %.2f | |\n",
                  l.daemon.p99_us / l.dds_only.p99_us, l.daemon.p99_us / l.dds_only_due.p99_us);
    }
    d.stop(10.0);
    // How many samples the sensor thread integrated and published itself (the daemon's log
    // at shutdown, daemon/README.md "Publish first"); the others waited for the fusion thread.
    std::smatch m;
    const std::string log = slurp(dir + "/d.err");
    if (std::regex_search(log, m, std::regex(R"(publish first: (\d+) of (\d+) samples)"))) {
      std::printf("| samples published from the sensor thread, %s | %s of %s | | | |\n",
                  l.daemon.shm ? "shared memory" : "UDP loopback", m[1].str().c_str(), m[2].str().c_str());
    }
    std::fflush(stdout);
  }

  // CPU and RSS: 500 Hz sensors, 100 Hz attitude, 10 Hz estimates, samples at 500 Hz.
  for (const char* samples : {"true", "false"}) {
    if (latency_only) break;
    const std::string config = fmt::format("{}/cpu_{}.yaml", dir, samples);
    write_config(config, {{R"(  domain_id: \d+)", "  " + domain},
                          {R"(command_domain_id: \d+)", command_domain},
                          {R"(  rate_hz: 100 )", "  rate_hz: 500 "},
                          {R"(samples: true)", fmt::format("samples: {}", samples)}});
    tools::Child d({daemon_path, "--config", config}, dir + "/d.out", dir + "/d.err");
    if (!wait_ready(dir + "/d.err")) return 1;
    std::this_thread::sleep_for(std::chrono::seconds(2));
    const double cpu0 = cpu_s_of(d.pid());
    const auto t0 = std::chrono::steady_clock::now();
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    const double cpu =
        (cpu_s_of(d.pid()) - cpu0) / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double rss = rss_mb_of(d.pid());
    std::printf(
        "| daemon at 500 Hz sensors, attitude 100 Hz, samples topic %s | CPU %.1f %% of one core | RSS %.1f MB | | |\n",
        samples[0] == 't' ? "on (500 Hz)" : "off", 100.0 * cpu, rss);
    std::fflush(stdout);
    d.stop(10.0);
  }
  roudi.stop(10.0);
  std::system(fmt::format("rm -rf '{}'", dir).c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return twinspin::guarded_main("bench_daemon", run, argc, argv); }
