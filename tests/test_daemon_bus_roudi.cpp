// RouDi going away under a daemon on shared memory: RouDi SIGTERMs its clients when it
// stops, and the daemon ends with the bus-lost exit status (not 0), naming RouDi, so that
// systemd's Restart=on-failure starts it again — on UDP while RouDi is not back
// (daemon/README.md, "RouDi going away").
#include <string>

#include <gtest/gtest.h>

#include "daemon/service.h"
#include "tests/support/daemon_runner.h"

namespace twinspin::testing {
namespace {

class DaemonRoudi : public DaemonTest {};

TEST_F(DaemonRoudi, RoudiStoppingEndsTheDaemonWithTheBusLostStatusAndTheRestartRunsOnUdp) {
  if (bus::roudi_running()) GTEST_SKIP() << "a RouDi runs on this machine";
  start_roudi();
  const std::string config = write_config({{"dds.shared_memory", "auto"}});
  start_daemon(config);
  ASSERT_TRUE(daemon_ready(60.0)) << daemon_log();
  ASSERT_NE(daemon_log().find("(shared memory): "), std::string::npos) << daemon_log();

  // WHEN RouDi stops (SIGTERM: it SIGTERMs its clients)
  EXPECT_EQ(roudi_.stop(30.0), 0) << "RouDi did not stop cleanly";

  // THEN the daemon ends with the bus-lost status, saying why
  EXPECT_EQ(daemon_.wait(30.0), daemon::kExitBusLost) << daemon_log();
  EXPECT_NE(daemon_log().find("from RouDi (pid"), std::string::npos) << daemon_log();
  EXPECT_NE(daemon_log().find("the shared-memory bus is going away"), std::string::npos) << daemon_log();

  // AND started again (as systemd does), it runs on UDP
  daemon_ = Child({TWINSPIN_DAEMON_PATH, "--config", config}, path("restart.out"), path("restart.err"));
  const auto log = [&] { return slurp(path("restart.err")); };
  ASSERT_TRUE(eventually(60.0, [&] { return log().find("ready: sensors and filter running") != std::string::npos; }))
      << log();
  EXPECT_NE(log().find("(UDP): "), std::string::npos) << log();
  EXPECT_EQ(daemon_.stop(20.0), 0) << log();
}

}  // namespace
}  // namespace twinspin::testing
