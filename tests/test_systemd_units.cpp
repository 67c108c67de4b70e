// The unit files pass `systemd-analyze verify` with no output at all (it exits 0 on
// warnings, so any stderr fails the test). ExecStart points at installed paths; the test
// verifies copies with twinspind's path replaced by the build's and the config path by
// the source tree's (the files must exist for verify). A broken copy must be caught.
// The udev rules give the device nodes the unit allows to the groups the sysusers snippet
// creates (udevadm of systemd 252 has no `verify`: the rule lines are parsed here).
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "tests/support/daemon_runner.h"

namespace {

class SystemdUnits : public twinspin::testing::ToolTest {
 protected:
  /// Copies systemd/<name> into the temp dir with installed paths replaced; returns the copy.
  std::string copy_unit(const std::string& name, const std::string& extra = "") {
    std::string text = twinspin::testing::slurp(fmt::format("{}/systemd/{}", TWINSPIN_SOURCE_DIR, name));
    EXPECT_FALSE(text.empty()) << name;
    text = std::regex_replace(text, std::regex("/usr/bin/twinspind"), TWINSPIN_DAEMON_PATH);
    text = std::regex_replace(text, std::regex("/etc/twinspin/twinspin.yaml"),
                              fmt::format("{}/config/twinspin.yaml", TWINSPIN_SOURCE_DIR));
    text = std::regex_replace(text, std::regex("/etc/twinspin/roudi.toml"),
                              fmt::format("{}/config/roudi.toml", TWINSPIN_SOURCE_DIR));
    const std::string p = path(name);
    std::ofstream(p) << text << extra;
    return p;
  }

  /// systemd-analyze verify on the files; returns its stderr (and stdout), rc in `rc`.
  std::string verify(const std::string& files, int& rc) {
    const std::string cmd = fmt::format("systemd-analyze verify {} >'{}' 2>&1", files, path("verify.txt"));
    rc = WEXITSTATUS(std::system(cmd.c_str()));
    return twinspin::testing::slurp(path("verify.txt"));
  }
};

}  // namespace

TEST_F(SystemdUnits, VerifyWithoutAnyWarning) {
  const std::string daemon = copy_unit("twinspind.service");
  const std::string roudi = copy_unit("twinspin-roudi.service");
  int rc = -1;
  const std::string out = verify(fmt::format("'{}' '{}'", daemon, roudi), rc);
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(out, "");
}

TEST_F(SystemdUnits, BrokenUnitIsCaught) {
  const std::string bad = copy_unit("twinspind.service", "Bogus=1\n");
  int rc = -1;
  EXPECT_NE(verify(fmt::format("'{}'", bad), rc).find("Unknown key 'Bogus'"), std::string::npos);
}

TEST_F(SystemdUnits, DaemonUnitKeepsDevicesAndRealTimeAndIsHardened) {
  const std::string text = twinspin::testing::slurp(fmt::format("{}/systemd/twinspind.service", TWINSPIN_SOURCE_DIR));
  for (const char* must : {"Type=notify",
                           "WatchdogSec=",
                           "Restart=on-failure",
                           "RestartPreventExitStatus=2",
                           "User=twinspin",
                           "StateDirectory=",
                           "ConfigurationDirectory=",
                           "DeviceAllow=char-gpiochip",
                           "DeviceAllow=char-i2c",
                           "LimitRTPRIO=",
                           "LimitMEMLOCK=infinity",
                           "ProtectSystem=strict",
                           "ReadWritePaths=/tmp",
                           "Wants=twinspin-roudi.service",
                           "After=twinspin-roudi.service",
                           "After=time-sync.target",
                           "StartLimitIntervalSec=0",
                           "IPAddressDeny=any",
                           "IPAddressAllow=localhost",
                           "MemoryMax=",
                           "TasksMax="})
    EXPECT_NE(text.find(must), std::string::npos) << must;
  // BindsTo=/PartOf= RouDi would stop the daemon with RouDi; RemoveIPC= would delete RouDi's
  // shared memory (same user) whenever the daemon stops; PrivateTmp= hides iceoryx's sockets.
  for (const char* never :
       {"PrivateDevices=yes", "RestrictRealtime=yes", "BindsTo=", "PartOf=", "RemoveIPC=yes", "PrivateTmp=yes"})
    EXPECT_EQ(text.find(std::string("\n") + never), std::string::npos) << never;  // as a setting, not in a comment
  // systemd's own exposure score (0 best .. 10 worst).
  const std::string cmd = fmt::format("systemd-analyze security --offline=true '{}' 2>&1 | tail -1 >'{}'",
                                      copy_unit("twinspind.service"), path("security.txt"));
  ASSERT_EQ(WEXITSTATUS(std::system(cmd.c_str())), 0);
  const std::string score = twinspin::testing::slurp(path("security.txt"));
  std::smatch m;
  ASSERT_TRUE(std::regex_search(score, m, std::regex(R"(level for .*: (\d+\.\d+))"))) << score;
  EXPECT_LE(std::stod(m[1].str()), 2.4) << score;
}

TEST_F(SystemdUnits, RoudiUnitRestartsARunningDaemonOnceItAcceptsClients) {
  const std::string text =
      twinspin::testing::slurp(fmt::format("{}/systemd/twinspin-roudi.service", TWINSPIN_SOURCE_DIR));
  const auto wait = text.find("ExecStartPost=/usr/bin/timeout 10 /bin/sh -c 'until test -S /tmp/roudi;");
  const auto restart = text.find("ExecStartPost=+/bin/systemctl --no-block try-restart twinspind.service");
  ASSERT_NE(wait, std::string::npos);
  ASSERT_NE(restart, std::string::npos);
  EXPECT_LT(wait, restart);  // ExecStartPost= lines run in order: the wait first
  EXPECT_NE(text.find("ReadWritePaths=/tmp"), std::string::npos);
}

namespace {

/// The `KEY=="v"` / `KEY="v"` pairs of one udev rule line (KEY{attr} kept whole).
std::map<std::string, std::string> udev_pairs(const std::string& line, std::string& error) {
  std::map<std::string, std::string> pairs;
  static const std::regex pair(R"re(\s*([A-Z_]+(?:\{[^}]*\})?)\s*(==|!=|\+=|-=|:=|=)\s*"([^"]*)"\s*(,|$))re");
  auto it = line.cbegin();
  std::smatch m;
  while (it != line.cend()) {
    if (!std::regex_search(it, line.cend(), m, pair, std::regex_constants::match_continuous)) {
      error = fmt::format("cannot parse '{}'", std::string(it, line.cend()));
      return pairs;
    }
    pairs[m[1].str() + m[2].str()] = m[3].str();
    it = m[0].second;
  }
  return pairs;
}

}  // namespace

TEST_F(SystemdUnits, UdevRulesGiveTheDevicesToTheSysusersGroups) {
  std::istringstream rules(twinspin::testing::slurp(fmt::format("{}/systemd/60-twinspin.rules", TWINSPIN_SOURCE_DIR)));
  const std::string sysusers =
      twinspin::testing::slurp(fmt::format("{}/systemd/twinspin.sysusers.conf", TWINSPIN_SOURCE_DIR));
  std::map<std::string, std::map<std::string, std::string>> by_subsystem;
  std::string line;
  for (int number = 1; std::getline(rules, line); ++number) {
    if (line.empty() || line[0] == '#') continue;
    std::string error;
    auto pairs = udev_pairs(line, error);
    ASSERT_EQ(error, "") << "60-twinspin.rules:" << number;
    for (const auto& [key, value] : pairs)
      EXPECT_TRUE(std::regex_match(key, std::regex(R"((SUBSYSTEM|KERNEL)==|(GROUP|MODE)=)")))
          << "60-twinspin.rules:" << number << ": unexpected key " << key;
    by_subsystem[pairs["SUBSYSTEM=="]] = pairs;
  }
  // libgpiod opens /dev/gpiochipN, the I2C driver /dev/i2c-N.
  const std::map<std::string, std::pair<std::string, std::string>> expected = {{"gpio", {"gpiochip[0-9]*", "gpio"}},
                                                                               {"i2c-dev", {"i2c-[0-9]*", "i2c"}}};
  ASSERT_EQ(by_subsystem.size(), expected.size());
  for (const auto& [subsystem, kernel_group] : expected) {
    auto& r = by_subsystem[subsystem];
    EXPECT_EQ(r["KERNEL=="], kernel_group.first) << subsystem;
    EXPECT_EQ(r["GROUP="], kernel_group.second) << subsystem;
    EXPECT_EQ(r["MODE="], "0660") << subsystem;
    // the group exists and the daemon's user is in it
    EXPECT_NE(sysusers.find("g " + kernel_group.second + " "), std::string::npos) << kernel_group.second;
    EXPECT_NE(sysusers.find("m twinspin " + kernel_group.second + "\n"), std::string::npos) << kernel_group.second;
  }
}

TEST_F(SystemdUnits, UdevRuleParserCatchesABrokenLine) {
  std::string error;
  udev_pairs(R"(SUBSYSTEM=="gpio", GROUP="gpio)", error);
  EXPECT_NE(error.find("cannot parse"), std::string::npos);
  error.clear();
  EXPECT_EQ(udev_pairs(R"(SUBSYSTEM=="gpio", GROUP="gpio")", error).at("GROUP="), "gpio");
  EXPECT_EQ(error, "");
}
