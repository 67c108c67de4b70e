// `twinspinctl monitor` against a running twinspind (simulator, UDP, no RouDi): on a pipe it
// prints plain lines (no escape sequences), on a pseudo-terminal it redraws one block in
// place (cursor home, colour) instead of scrolling.
#include <csignal>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include "daemon/bus/transport.h"
#include "tests/support/daemon_runner.h"

using twinspin::testing::eventually;
using twinspin::testing::lines_of;
using twinspin::testing::slurp;
using twinspin::testing::tool_path;

namespace {

std::size_t occurrences(const std::string& text, const std::string& part) {
  std::size_t n = 0;
  for (std::size_t p = text.find(part); p != std::string::npos; p = text.find(part, p + 1)) ++n;
  return n;
}

/// A program on a pseudo-terminal (forkpty): what it wrote, read as it comes.
class OnPty {
 public:
  explicit OnPty(const std::vector<std::string>& argv) {
    pid_ = ::forkpty(&master_, nullptr, nullptr, nullptr);
    if (pid_ == 0) {
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));  // NOLINT: execv's type
      args.push_back(nullptr);
      ::execv(args[0], args.data());
      ::_exit(127);
    }
  }
  OnPty(const OnPty&) = delete;
  OnPty& operator=(const OnPty&) = delete;
  ~OnPty() { stop(); }
  bool started() const { return pid_ > 0; }
  /// Reads what is there (without blocking); the whole output so far.
  const std::string& read() {
    char buf[4096];
    for (;;) {
      fd_set set;
      FD_ZERO(&set);
      FD_SET(master_, &set);
      timeval tv{0, 100000};
      if (::select(master_ + 1, &set, nullptr, nullptr, &tv) <= 0) break;
      const ssize_t n = ::read(master_, buf, sizeof buf);
      if (n <= 0) break;
      out_.append(buf, static_cast<std::size_t>(n));
    }
    return out_;
  }
  void stop() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      int st = 0;
      ::waitpid(pid_, &st, 0);
      pid_ = -1;
    }
    if (master_ >= 0) ::close(master_);
    master_ = -1;
  }

 private:
  pid_t pid_ = -1;
  int master_ = -1;
  std::string out_;
};

}  // namespace

class DaemonMonitor : public twinspin::testing::DaemonTest {
 protected:
  void SetUp() override {
    DaemonTest::SetUp();
    ASSERT_FALSE(twinspin::bus::roudi_running()) << "a RouDi runs on this machine: this test needs none";
    config_ = write_config({{"sim.duration_s", "100000"}, {"publish.samples", "false"}});
    start_daemon(config_);
    ASSERT_TRUE(daemon_ready(60.0)) << daemon_log();
  }
  std::string config_;
};

TEST_F(DaemonMonitor, OnAPipePlainLines) {
  // WHEN the monitor's output goes to a file
  twinspin::testing::Child mon({tool_path("twinspinctl").string(), "--config", config_, "--timeout", "60", "monitor"},
                               path("mon.out"), path("mon.err"));
  // THEN it prints one plain line per update, each with the mode, attitude and health
  ASSERT_TRUE(eventually(60.0, [&] { return lines_of(slurp(path("mon.out"))).size() >= 3; }))
      << slurp(path("mon.out")) << slurp(path("mon.err"));
  EXPECT_EQ(mon.stop(10.0), 0);
  const std::string out = slurp(path("mon.out"));
  EXPECT_EQ(out.find('\033'), std::string::npos) << "escape sequences off a terminal:\n" << out;
  for (const auto& line : lines_of(out)) {
    EXPECT_NE(line.find(" mode "), std::string::npos) << line;
    EXPECT_NE(line.find("heading"), std::string::npos) << line;
    EXPECT_NE(line.find("health imu_a="), std::string::npos) << line;
    EXPECT_NE(line.find("gnss "), std::string::npos) << line;
  }
}

TEST_F(DaemonMonitor, OnATerminalRedrawsInPlaceWithColour) {
  // WHEN the monitor runs on a pseudo-terminal
  OnPty mon({tool_path("twinspinctl").string(), "--config", config_, "--timeout", "60", "monitor"});
  ASSERT_TRUE(mon.started());
  // THEN it clears the screen once and redraws the block from the cursor home, in colour
  ASSERT_TRUE(eventually(60.0, [&] { return occurrences(mon.read(), "\033[H") >= 3; })) << mon.read();
  const std::string out = mon.read();
  EXPECT_EQ(occurrences(out, "\033[2J"), 1U) << "the whole screen is cleared once only";
  EXPECT_GE(occurrences(out, "\033[J"), 3U);
  EXPECT_NE(out.find("\033[32mok\033[0m"), std::string::npos) << out;
  EXPECT_NE(out.find("attitude"), std::string::npos) << out;
  // Every redraw is one block from the cursor home to "clear the rest": nothing scrolls
  for (std::size_t home = out.find("\033[H"), next = 0; home != std::string::npos; home = next) {
    next = out.find("\033[H", home + 1);
    if (next == std::string::npos) break;  // the last block may be cut short by the read
    EXPECT_EQ(out.substr(next - 3, 3), "\033[J") << out.substr(home, next - home);
  }
}
