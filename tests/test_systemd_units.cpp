// The unit files pass `systemd-analyze verify` with no output at all (it exits 0 on
// warnings, so any stderr fails the test). ExecStart points at installed paths; the test
// verifies copies with twinspind's path replaced by the build's and the config path by
// the source tree's (the files must exist for verify). A broken copy must be caught.
#include <fstream>
#include <regex>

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
  for (const char* must : {"Type=notify", "WatchdogSec=", "Restart=on-failure", "User=twinspin", "StateDirectory=",
                           "ConfigurationDirectory=", "DeviceAllow=char-gpiochip", "DeviceAllow=char-i2c",
                           "LimitRTPRIO=", "ProtectSystem=strict", "After=twinspin-roudi.service"})
    EXPECT_NE(text.find(must), std::string::npos) << must;
  for (const char* never : {"PrivateDevices=yes", "RestrictRealtime=yes"})
    EXPECT_EQ(text.find(never), std::string::npos) << never;
  // systemd's own exposure score (0 best .. 10 worst).
  const std::string cmd = fmt::format("systemd-analyze security --offline=true '{}' 2>&1 | tail -1 >'{}'",
                                      copy_unit("twinspind.service"), path("security.txt"));
  ASSERT_EQ(WEXITSTATUS(std::system(cmd.c_str())), 0);
  const std::string score = twinspin::testing::slurp(path("security.txt"));
  std::smatch m;
  ASSERT_TRUE(std::regex_search(score, m, std::regex(R"(level for .*: (\d+\.\d+))"))) << score;
  EXPECT_LT(std::stod(m[1].str()), 4.0) << score;
}
