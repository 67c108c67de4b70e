// Across the vehicle network: two network namespaces joined by a veth pair stand for two
// computers (addresses only inside them). twinspind runs in one with the dds: section of
// config/vehicle-network.yaml (multicast discovery on the veth), twinspinctl in the other
// with that file as its whole config: the attitude arrives, a command is answered, and a
// peer without credentials (DDS Security off) or with another CA's is never heard. UDP
// only (RouDi is per host). Needs root or CAP_NET_ADMIN (`ip netns add`); skipped where
// namespaces cannot be made.
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "daemon/config.h"
#include "tests/support/daemon_runner.h"

using twinspin::testing::lines_of;
using twinspin::testing::slurp;
using twinspin::testing::tool_path;

namespace {

/// Runs a shell command line; true when it exits 0. Its output goes to `log`.
bool sh(const std::string& cmd, const std::string& log) {
  const int rc = std::system(fmt::format("{} >>'{}' 2>&1", cmd, log).c_str());
  return WIFEXITED(rc) && WEXITSTATUS(rc) == 0;
}

}  // namespace

class DaemonNetns : public twinspin::testing::DaemonTest {
 protected:
  void SetUp() override {
    DaemonTest::SetUp();
    if (HasFatalFailure()) return;
    const int id = static_cast<int>(::getpid() % 100000);
    ns_a_ = fmt::format("tsa{}", id);
    ns_b_ = fmt::format("tsb{}", id);
    if_a_ = fmt::format("tva{}", id);
    if_b_ = fmt::format("tvb{}", id);
    addr_a_ = fmt::format("10.213.{}.1", id % 250);
    addr_b_ = fmt::format("10.213.{}.2", id % 250);
    log_ = path("netns.log");
    if (!sh(fmt::format("ip netns add {}", ns_a_), log_)) {
      GTEST_SKIP() << "cannot make network namespaces here (needs root or CAP_NET_ADMIN; `ip netns add` said: "
                   << slurp(log_) << "): the two-host test is skipped";
    }
    made_a_ = true;
    made_b_ = sh(fmt::format("ip netns add {}", ns_b_), log_);
    ASSERT_TRUE(made_b_) << slurp(log_);
    for (const std::string& cmd : {
             fmt::format("ip link add {} type veth peer name {}", if_a_, if_b_),
             fmt::format("ip link set {} netns {}", if_a_, ns_a_),
             fmt::format("ip link set {} netns {}", if_b_, ns_b_),
             fmt::format("ip -n {} addr add {}/24 dev {}", ns_a_, addr_a_, if_a_),
             fmt::format("ip -n {} addr add {}/24 dev {}", ns_b_, addr_b_, if_b_),
             fmt::format("ip -n {} link set {} up", ns_a_, if_a_),
             fmt::format("ip -n {} link set {} up", ns_b_, if_b_),
             fmt::format("ip -n {} link set lo up", ns_a_),
             fmt::format("ip -n {} link set lo up", ns_b_),
         })
      ASSERT_TRUE(sh(cmd, log_)) << cmd << "\n" << slurp(log_);
  }
  void TearDown() override {
    daemon_.stop(10.0);
    DaemonTest::TearDown();
    // Deleting a namespace deletes its end of the veth pair, and so the pair.
    if (made_a_) sh(fmt::format("ip netns del {}", ns_a_), "/dev/null");
    if (made_b_) sh(fmt::format("ip netns del {}", ns_b_), "/dev/null");
  }

  /// config/vehicle-network.yaml for this test: its domains and prefix, the interface of
  /// one namespace, UDP only, the security files in `certs`.
  std::string vehicle_text(const std::string& interface, const std::string& certs) const {
    return twinspin::testing::edited_yaml(slurp(fmt::format("{}/config/vehicle-network.yaml", TWINSPIN_SOURCE_DIR)),
                                          {{"dds.domain_id", fmt::format("{}", domain_)},
                                           {"dds.command_domain_id", fmt::format("{}", domain_ + 1)},
                                           {"dds.topic_prefix", fmt::format("{}", prefix_)},
                                           {"dds.shared_memory", "off"},
                                           {"dds.interface", fmt::format("{}", interface)},
                                           {"dds.security.dir", fmt::format("{}", certs)}});
  }

  /// twinspinctl in namespace B with a config file; exit code, stdout, stderr.
  int ctl_b(const std::string& config, const std::string& args, std::string& out, std::string& err) const {
    const std::string cmd =
        fmt::format("ip netns exec {} '{}' --config '{}' {} >'{}' 2>'{}'", ns_b_, tool_path("twinspinctl").string(),
                    config, args, path("ctl.out"), path("ctl.err"));
    const int rc = std::system(cmd.c_str());
    out = slurp(path("ctl.out"));
    err = slurp(path("ctl.err"));
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  }

  std::string ns_a_, ns_b_, if_a_, if_b_, addr_a_, addr_b_, log_;
  bool made_a_ = false, made_b_ = false;
};

TEST_F(DaemonNetns, AttitudeArrivesCommandsAreAnsweredAndPeersWithoutCredentialsAreRefused) {
  // GIVEN twinspind in namespace A on the simulator, its dds: section the shipped
  // vehicle-network one (multicast discovery) on A's end of the veth pair
  ASSERT_TRUE(twinspin::testing::make_dds_certs(path("dds-certs")));
  const YAML::Node daemon_dds = YAML::Load(vehicle_text(if_a_, path("dds-certs")))["dds"];
  ASSERT_TRUE(daemon_dds["multicast"].as<bool>());
  YAML::Node base = YAML::LoadFile(fmt::format("{}/config/sim.yaml", TWINSPIN_SOURCE_DIR));
  ASSERT_TRUE(base["dds"].IsMap());
  base["dds"] = daemon_dds;
  const std::string config =
      write_config_text({{"publish.samples", "false"}, {"sim.gnss_rate_hz", "0"}}, "daemon.yaml", YAML::Dump(base));
  const twinspin::daemon::DaemonConfig c = twinspin::daemon::load_daemon_config(config);
  ASSERT_EQ(c.dds.transport.interface, if_a_);
  ASSERT_TRUE(c.dds.transport.multicast);
  ASSERT_TRUE(c.dds.transport.peers.empty());
  daemon_ = twinspin::testing::Child({"/bin/ip", "netns", "exec", ns_a_, TWINSPIN_DAEMON_PATH, "--config", config},
                                     path("daemon.out"), path("daemon.err"));
  ASSERT_TRUE(daemon_ready(60.0)) << daemon_log();

  // AND twinspinctl in namespace B with the shipped file as its whole config (B's interface)
  const std::string ctl_config = path("vehicle.yaml");
  std::ofstream(ctl_config) << vehicle_text(if_b_, path("dds-certs"));

  // WHEN it reads the attitude: THEN it arrives from the other host
  std::string out, err;
  ASSERT_EQ(ctl_b(ctl_config, "--timeout 60 echo attitude --json --count 10", out, err), 0) << err << daemon_log();
  const auto lines = lines_of(out);
  ASSERT_EQ(lines.size(), 10U) << out;
  for (const auto& line : lines) EXPECT_NE(line.find("\"q_b_n\""), std::string::npos) << line;

  // WHEN a peer without credentials (DDS Security off) and one with another CA's command
  // THEN neither is heard: no twinspind on their command domain
  const std::string plain = path("plain.yaml");
  std::ofstream(plain) << twinspin::testing::edited_yaml(vehicle_text(if_b_, path("dds-certs")),
                                                         {{"dds.security.enabled", "false"}});
  EXPECT_EQ(ctl_b(plain, "--timeout 5 mode alignment --heading-deg 45", out, err), 2) << out << err;
  EXPECT_NE(err.find("no twinspind on command domain"), std::string::npos) << err;
  ASSERT_TRUE(twinspin::testing::make_dds_certs(path("other-ca")));
  const std::string foreign = path("foreign.yaml");
  std::ofstream(foreign) << vehicle_text(if_b_, path("other-ca"));
  EXPECT_EQ(ctl_b(foreign, "--timeout 5 mode alignment --heading-deg 45", out, err), 2) << out << err;
  EXPECT_NE(err.find("no twinspind on command domain"), std::string::npos) << err;

  // WHEN the certified twinspinctl asks for a re-alignment: THEN it is answered
  EXPECT_EQ(ctl_b(ctl_config, "--timeout 60 mode alignment --heading-deg 10", out, err), 0) << out << err;
  EXPECT_NE(out.find("accepted"), std::string::npos) << out;

  // AND that is the only command the daemon ever had (Health, read across the link)
  ASSERT_TRUE(twinspin::testing::eventually(60.0,
                                            [&] {
                                              return ctl_b(ctl_config, "--timeout 30 status", out, err) == 0 &&
                                                     out.find("commands 1 (0 refused") != std::string::npos;
                                            }))
      << out << err;
  EXPECT_EQ(daemon_.stop(30.0), 0) << daemon_log();
}
