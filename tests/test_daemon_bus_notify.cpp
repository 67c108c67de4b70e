// The systemd notify protocol as twinspind speaks it, received on a socket of the test's
// own (NOTIFY_SOCKET): READY=1 with STATUS once the filter runs, WATCHDOG=1 while the
// threads progress, STATUS on a mode change, STOPPING=1 at SIGTERM.
#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "tests/support/daemon_runner.h"

namespace {

class NotifySocket {
 public:
  NotifySocket()
      : path_(fmt::format("/tmp/twinspin_notify_{}", getpid())), fd_(socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK, 0)) {
    unlink(path_.c_str());
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", path_.c_str());
    // NOLINTNEXTLINE(cppcoreguidelines-pro-type-reinterpret-cast): the sockets API takes sockaddr*
    ok_ = bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
  }
  ~NotifySocket() {
    close(fd_);
    unlink(path_.c_str());
  }
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;
  [[nodiscard]] bool ok() const { return ok_; }
  [[nodiscard]] const std::string& path() const { return path_; }
  /// Every message received so far, appended to `all`.
  void drain(std::vector<std::string>& all) const {
    char buf[4096];
    for (;;) {
      const ssize_t n = recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) return;
      all.emplace_back(buf, static_cast<std::size_t>(n));
    }
  }

 private:
  std::string path_;
  int fd_ = -1;
  bool ok_ = false;
};

bool any_contains(const std::vector<std::string>& msgs, const std::string& what) {
  return std::ranges::any_of(msgs, [&](const std::string& m) { return m.find(what) != std::string::npos; });
}

}  // namespace

class DaemonNotify : public twinspin::testing::DaemonTest {};

TEST_F(DaemonNotify, ReadyStatusWatchdogAndStopping) {
  NotifySocket sock;
  ASSERT_TRUE(sock.ok());
  const std::string config = write_config({{"sim.time_scale", "10"}, {"dds.shared_memory", "off"}});
  setenv("NOTIFY_SOCKET", sock.path().c_str(), 1);
  setenv("WATCHDOG_USEC", "400000", 1);  // WATCHDOG=1 at least every 0.1 s then
  start_daemon(config);
  unsetenv("NOTIFY_SOCKET");
  unsetenv("WATCHDOG_USEC");
  std::vector<std::string> msgs;
  // Levelling (10 s simulated) ends after ~1 s at 10x: mode autonomous.
  const bool seen = twinspin::testing::eventually(60.0, [&] {
    sock.drain(msgs);
    return any_contains(msgs, "STATUS=mode autonomous");
  });
  EXPECT_TRUE(seen) << daemon_log();
  ASSERT_FALSE(msgs.empty());
  EXPECT_NE(msgs.front().find("READY=1"), std::string::npos) << msgs.front();
  EXPECT_NE(msgs.front().find("STATUS=mode alignment, bus UDP"), std::string::npos) << msgs.front();
  std::size_t watchdogs = 0;
  for (const auto& m : msgs) watchdogs += m == "WATCHDOG=1" ? 1 : 0;
  EXPECT_GE(watchdogs, 3u);
  EXPECT_EQ(daemon_.stop(10.0), 0);
  sock.drain(msgs);
  EXPECT_EQ(msgs.back(), "STOPPING=1");
}
