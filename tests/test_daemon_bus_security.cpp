// twinspind's command domain under DDS Security, end to end (daemon and twinspinctl as
// processes, other participants in this process through the Cyclone C API):
//   * twinspinctl's identity commands; a participant without credentials, or with a
//     certificate of another CA, never reaches the daemon (Health counts no command of
//     theirs); an identity whose permissions do not allow commands cannot even make them;
//   * a repeated request id is answered again and not run again;
//   * a flood from one client is rate-limited with a reply saying so while Health keeps
//     coming at its rate and no thread stalls;
//   * a reply's reason is printed by twinspinctl with its control characters escaped;
//   * GNSS fixes on the data domain are not read; on the command domain, the `gnss`
//     identity's fixes are, and one stamped in the future is refused and counted.
#include <atomic>
#include <chrono>
#include <optional>
#include <thread>

#include <gtest/gtest.h>

#include "daemon/backends.h"
#include "daemon/bus/domains.h"
#include "daemon/config.h"
#include "fusion/error_filter_options.h"  // kDeg
#include "tests/support/daemon_runner.h"
#include "tests/support/dds_certs.h"
#include "tests/support/health_watch.h"

using namespace twinspin;
using twinspin::testing::eventually;
using twinspin::testing::HealthWatch;
using twinspin::testing::slurp;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// A command client of its own: a participant on the command domain as `who` (security
/// as in `o`), a Command writer and a CommandReply reader.
struct Client {
  Client(const bus::BusOptions& o, const bus::Identity& who)
      : cmd(o, who),
        writer(cmd.participant(), cmd.command(), bus::kCommandQos),
        reader(cmd.participant(), cmd.reply(), bus::kCommandQos) {}
  /// Both ends matched with the daemon's (secure discovery takes a handshake: generous).
  bool matched(double timeout_s) {
    return eventually(timeout_s, [&] { return writer.matched() > 0 && reader.matched() > 0; });
  }
  void send(std::uint64_t id, const std::string& name, std::optional<double> heading_rad = std::nullopt) {
    twinspin_bus_Command c{};
    c.request_id = id;
    c.client = const_cast<char*>(client.c_str());  // NOLINT(cppcoreguidelines-pro-type-const-cast): C type
    c.name = const_cast<char*>(name.c_str());      // NOLINT(cppcoreguidelines-pro-type-const-cast): C type
    c.has_heading = heading_rad.has_value();
    c.heading_rad = heading_rad.value_or(0.0);
    writer.write(c);
  }
  struct Reply {
    std::uint64_t id;
    bool accepted;
    std::string reason;
  };
  /// Takes the replies waiting into `replies`.
  void collect() {
    reader.take([&](const twinspin_bus_CommandReply& r) {
      replies.push_back({r.request_id, r.accepted, r.reason != nullptr ? r.reason : ""});
    });
  }
  std::size_t replies_to(std::uint64_t id) const {
    std::size_t n = 0;
    for (const auto& r : replies) n += r.id == id ? 1 : 0;
    return n;
  }

  bus::CommandDomain cmd;
  bus::Writer<twinspin_bus_Command> writer;
  bus::Reader<twinspin_bus_CommandReply> reader;
  std::string client = "security-test";
  std::vector<Reply> replies;
};

}  // namespace

class DaemonBusSecurity : public twinspin::testing::DaemonTest {
 protected:
  /// config/sim.yaml next to its own security files (write_config); real time, no simulated GNSS.
  std::string secured_config(const std::vector<std::pair<std::string, std::string>>& edits = {}) {
    auto all = edits;
    all.emplace_back("sim.gnss_rate_hz", "0");
    all.emplace_back("gnss.source", "bus");
    return write_config(all);
  }
  /// Starts twinspind on secured_config() and waits until it runs; its configuration.
  daemon::DaemonConfig start_secured() {
    const std::string config = secured_config();
    start_daemon(config);
    EXPECT_TRUE(daemon_ready(20.0)) << daemon_log();
    return daemon::load_daemon_config(config);
  }
};

TEST_F(DaemonBusSecurity, OnlyTheCertifiedClientCommandsThePlainAndTheForeignNeverReachTheDaemon) {
  const std::string config = secured_config();
  const daemon::DaemonConfig c = daemon::load_daemon_config(config);
  ASSERT_TRUE(c.dds.security.enabled);
  start_daemon(config);
  ASSERT_TRUE(daemon_ready(20.0)) << daemon_log();
  EXPECT_NE(daemon_log().find("DDS Security: authenticated, access-controlled, encrypted"), std::string::npos);
  HealthWatch health(c.dds);

  // WHEN a participant without credentials writes mode.alignment with heading 90 deg,
  // the same request id ten times, for as long as a secure handshake takes
  {
    bus::BusOptions plain = c.dds;
    plain.security.enabled = false;
    Client p(plain, {});
    const auto t0 = Clock::now();
    while (seconds_since(t0) < 3.0) {
      EXPECT_EQ(p.writer.matched(), 0u) << "a plain participant matched the secured daemon";
      p.send(90, "mode.alignment", 90.0 * kDeg);
      std::this_thread::sleep_for(std::chrono::milliseconds(300));  // pacing the writes, not waiting for a result
    }
    p.collect();
    EXPECT_TRUE(p.replies.empty());
  }
  // AND twinspinctl with a certificate of another CA asks for a re-alignment
  ASSERT_TRUE(twinspin::testing::make_dds_certs(path("other-ca")));
  const std::string foreign = write_config(
      {{"sim.gnss_rate_hz", "0"}, {"gnss.source", "bus"}, {"dds.security.dir", "other-ca"}}, "foreign.yaml");
  std::string out, err;
  EXPECT_EQ(ctl(foreign, "--timeout 5 mode alignment --heading-deg 45", out, err), 2) << out << err;
  EXPECT_NE(err.find("no twinspind on command domain"), std::string::npos) << err;
  // AND an identity allowed only GNSS fixes tries to make a command writer
  {
    bus::CommandDomain g(c.dds, twinspin::testing::gnss_identity(path("dds-certs")));
    EXPECT_THROW(bus::Writer<twinspin_bus_Command>(g.participant(), g.command(), bus::kCommandQos), bus::DdsError);
  }
  // THEN the certified twinspinctl is answered (the handshake included) ...
  const auto t0 = Clock::now();
  EXPECT_EQ(ctl(config, "mode alignment --heading-deg 10", out, err), 0) << out << err;
  const double ctl_s = seconds_since(t0);
  std::printf("twinspinctl mode alignment over DDS Security: %.2f s (process start, handshake, reply)\n", ctl_s);
  EXPECT_NE(out.find("accepted"), std::string::npos) << out;
  // ... and it is the only command the daemon ever received (the others came before it)
  ASSERT_TRUE(health.until(30.0, [](const twinspin_bus_Health& h) { return h.commands >= 1; })) << daemon_log();
  EXPECT_EQ(health.last.commands, 1u);
  EXPECT_EQ(health.last.commands_refused, 0u);
  const std::string log = daemon_log();
  EXPECT_EQ(log.find("#90 "), std::string::npos) << log;
}

TEST_F(DaemonBusSecurity, ARepeatedRequestIdIsAnsweredAgainAndNotRunAgain) {
  const daemon::DaemonConfig c = start_secured();
  HealthWatch health(c.dds);
  // (a re-alignment is refused until the stillness window is full)
  ASSERT_TRUE(
      health.until(30.0, [](const twinspin_bus_Health& h) { return h.alignment.still_known && h.alignment.still; }));
  Client ctl_id(c.dds, c.dds.security.ctl);
  ASSERT_TRUE(ctl_id.matched(30.0));
  // The first request is sent until a reply comes (every retry with the same id, so the
  // daemon runs it once whatever arrives twice; replies are transient-local, kCommandQos).
  std::uint64_t id = 7001;
  ASSERT_TRUE(eventually(30.0, [&] {
    ctl_id.send(id, "mode.alignment", 90.0 * kDeg);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    ctl_id.collect();
    return ctl_id.replies_to(id) > 0;
  }));
  // WHEN the same request id comes twice more
  const std::size_t before = ctl_id.replies_to(id);
  ctl_id.send(id, "mode.alignment", 90.0 * kDeg);
  ctl_id.send(id, "mode.alignment", 90.0 * kDeg);
  ASSERT_TRUE(eventually(20.0, [&] {
    ctl_id.collect();
    return ctl_id.replies_to(id) >= before + 2;
  }));
  // THEN every copy is answered, the first accepted, the others as repeats
  ASSERT_FALSE(ctl_id.replies.empty());
  EXPECT_TRUE(ctl_id.replies.front().accepted) << ctl_id.replies.front().reason;
  for (std::size_t i = 1; i < ctl_id.replies.size(); ++i) {
    EXPECT_TRUE(ctl_id.replies[i].accepted);
    EXPECT_NE(ctl_id.replies[i].reason.find("repeated request id, not run again"), std::string::npos)
        << ctl_id.replies[i].reason;
  }
  // AND the daemon ran it once: every other copy it received counted as a repeat, one log line
  ASSERT_TRUE(health.until(
      30.0, [&](const twinspin_bus_Health& h) { return h.commands >= 3 && h.commands == h.commands_repeated + 1; }))
      << "commands " << health.last.commands << ", repeated " << health.last.commands_repeated;
  const std::string log = daemon_log();
  const std::string line = fmt::format("command mode.alignment #{} from security-test: accepted", id);
  const std::size_t first = log.find(line);
  ASSERT_NE(first, std::string::npos) << log;
  EXPECT_EQ(log.find(line, first + 1), std::string::npos) << "run twice:\n" << log;
}

TEST_F(DaemonBusSecurity, AFloodIsRateLimitedWithAReplyWhileHealthKeepsItsRate) {
  const daemon::DaemonConfig c = start_secured();
  ASSERT_DOUBLE_EQ(c.publish.health_hz, 1.0);
  Client flooder(c.dds, c.dds.security.ctl);
  ASSERT_TRUE(flooder.matched(30.0));
  HealthWatch health(c.dds);
  ASSERT_TRUE(health.until(20.0, [](const twinspin_bus_Health&) { return true; }));
  const std::uint64_t steps_before = health.last.filter_steps;

  // WHEN one client sends ~2000 commands/s (400 times the rate limit) for 8 s
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> sent{0};
  std::thread flood([&] {
    std::uint64_t id = 1'000'000;
    while (!stop.load()) {
      for (int i = 0; i < 100; ++i) flooder.send(++id, "mode.autonomous");
      sent += 100;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));  // pacing the flood
    }
  });
  // THEN Health keeps coming at 1 Hz: every gap under 3 s, at least 6 in 8 s
  std::vector<double> arrivals;
  const auto t0 = Clock::now();
  while (seconds_since(t0) < 8.0) {
    health.until(0.5, [&](const twinspin_bus_Health&) {
      arrivals.push_back(seconds_since(t0));
      return true;
    });
  }
  stop.store(true);
  flood.join();
  double worst_gap = arrivals.empty() ? 8.0 : arrivals.front();
  for (std::size_t i = 1; i < arrivals.size(); ++i) worst_gap = std::max(worst_gap, arrivals[i] - arrivals[i - 1]);
  std::printf("flood: %llu commands in 8 s; %zu Health, largest gap %.2f s\n",
              static_cast<unsigned long long>(sent.load()), arrivals.size(), worst_gap);
  EXPECT_GE(arrivals.size(), 6u);
  EXPECT_LT(worst_gap, 3.0);
  // AND the filter went on, no thread stalled, and the flood was limited and told so
  EXPECT_GT(health.last.filter_steps, steps_before);
  EXPECT_GT(health.last.commands_rate_limited, 1000u);
  EXPECT_EQ(daemon_log().find("makes no progress"), std::string::npos) << daemon_log();
  ASSERT_TRUE(eventually(10.0, [&] {
    flooder.collect();
    for (const auto& r : flooder.replies) {
      if (!r.accepted && r.reason.find("rate limit") != std::string::npos) return true;
    }
    return false;
  }));
  // Replies to refusals come at the rate limit, not at the flood's rate.
  EXPECT_LT(flooder.replies.size(), 200u);
}

TEST_F(DaemonBusSecurity, TwinspinctlPrintsAReplysControlCharactersEscaped) {
  // GIVEN a participant with the daemon's identity that answers every command with a
  // reason full of terminal escape sequences (no twinspind runs)
  const std::string config = secured_config();
  const daemon::DaemonConfig c = daemon::load_daemon_config(config);
  std::atomic<bool> stop{false};
  std::thread fake([&] {
    bus::CommandDomain d(c.dds, c.dds.security.daemon);
    bus::Reader<twinspin_bus_Command> commands(d.participant(), d.command(), bus::kCommandQos);
    bus::Writer<twinspin_bus_CommandReply> replies(d.participant(), d.reply(), bus::kCommandQos);
    std::string reason = "\x1b[2J\x1b]0;owned\x07\x1b[31mred\r\n";
    while (!stop.load()) {
      commands.take([&](const twinspin_bus_Command& cmd) {
        twinspin_bus_CommandReply r{};
        r.request_id = cmd.request_id;
        r.client = cmd.client;
        r.accepted = false;
        r.reason = reason.data();
        replies.write(r);
      });
      std::this_thread::sleep_for(std::chrono::milliseconds(10));  // polling the reader
    }
  });
  // WHEN twinspinctl sends a command
  std::string out, err;
  const int rc = ctl(config, "--timeout 30 mode autonomous", out, err);
  stop.store(true);
  fake.join();
  // THEN it prints the refusal with the escapes shown, never sent to the terminal
  EXPECT_EQ(rc, 1) << out << err;
  EXPECT_NE(err.find("refused: \\x1b[2J\\x1b]0;owned\\x07\\x1b[31mred\\x0d\\x0a"), std::string::npos) << err;
  EXPECT_EQ(err.find('\x1b'), std::string::npos);
  EXPECT_EQ(out.find('\x1b'), std::string::npos);
}

TEST_F(DaemonBusSecurity, GnssFixesComeOnlyFromTheSecuredDomainAndAFutureStampIsRefused) {
  const daemon::DaemonConfig c = start_secured();
  HealthWatch health(c.dds);
  const auto fix = [&](std::int64_t stamp_ns) {
    twinspin_bus_GnssFix f{};
    f.stamp_ns = stamp_ns;
    f.latitude_rad = c.estimator.latitude;
    f.sigma_velocity_mps = 0.1;
    f.sigma_position_m = 2.0;
    return f;
  };
  // WHEN fixes are written on the data domain (which may be shared memory): nobody reads them
  {
    const bus::Topic spoof(health.data.participant(), twinspin_bus_GnssFix_desc, c.dds.topic_prefix + "gnss_fix");
    bus::Writer<twinspin_bus_GnssFix> w(health.data.participant(), spoof, bus::kStreamQos);
    for (int i = 0; i < 20; ++i) {
      EXPECT_EQ(w.matched(), 0u);
      w.write(fix(daemon::monotonic_ns()));
      std::this_thread::sleep_for(std::chrono::milliseconds(100));  // pacing the writes
    }
  }
  // AND the `gnss` identity writes one fix stamped 5 s ahead, then good ones on the command domain
  bus::Identity gnss{path("dds-certs/gnss.pem"), path("dds-certs/gnss_key.pem"),
                     path("dds-certs/gnss_permissions.p7s")};
  bus::CommandDomain d(c.dds, gnss);
  bus::Writer<twinspin_bus_GnssFix> w(d.participant(), d.gnss(), bus::kStreamQos);
  ASSERT_TRUE(eventually(30.0, [&] { return w.matched() > 0; }));
  // Once the daemon's reader has matched ours (the secure handshake), a write reaches it:
  // the future-stamped fix is repeated until the daemon counts it.
  ASSERT_TRUE(eventually(30.0, [&] {
    w.write(fix(daemon::monotonic_ns() + 5'000'000'000LL));
    return health.until(1.5, [](const twinspin_bus_Health& h) { return h.gnss.refused_future > 0; });
  })) << daemon_log();
  const std::uint64_t received_at_future = health.last.gnss.received;
  EXPECT_EQ(health.last.gnss.received, health.last.gnss.refused_future) << "no data-domain fix may be counted";
  // THEN the good fixes after it are taken (counted valid: `unused` while gnss_aided is not requested)
  ASSERT_TRUE(eventually(30.0, [&] {
    w.write(fix(daemon::monotonic_ns()));
    return health.until(1.5, [](const twinspin_bus_Health& h) { return h.gnss.unused >= 3; });
  })) << daemon_log();
  EXPECT_GT(health.last.gnss.received, received_at_future);
  EXPECT_EQ(health.last.gnss.invalid, 0u);
}
