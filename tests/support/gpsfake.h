// A real gpsd for tests: gpsfake (Debian gpsd-clients) starts a private gpsd on a free
// TCP port of the loopback and feeds it an NMEA log through a pseudo-terminal, one
// sentence per `cycle_s`, repeating the log until stopped. Run as root (CI), gpsfake and
// its gpsd run as `nobody` (setpriv): the tests never run gpsd privileged. SIGTERM to
// gpsfake stops its gpsd too (a gpsd restart = stop() then start() on the same port).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include "tests/support/eventually.h"
#include "tools/lib/child_process.h"

namespace twinspin::testing {

inline constexpr const char* kGpsfake = "/usr/bin/gpsfake";

inline bool gpsfake_installed() {
  return std::filesystem::exists(kGpsfake) && std::filesystem::exists("/usr/sbin/gpsd");
}

/// A TCP port of 127.0.0.1 free now (the kernel's choice); 0 on failure.
inline int free_tcp_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return 0;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  int port = 0;
  // NOLINTNEXTLINE(cppcoreguidelines-pro-type-reinterpret-cast): the sockets API
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) ==
          0)  // NOLINT(cppcoreguidelines-pro-type-reinterpret-cast)
    port = ntohs(a.sin_port);
  ::close(fd);
  return port;
}

/// True when something accepts TCP connections on 127.0.0.1:port.
inline bool tcp_listening(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return false;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  // NOLINTNEXTLINE(cppcoreguidelines-pro-type-reinterpret-cast): the sockets API
  const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return ok;
}

class Gpsfake {
 public:
  /// `log` must be readable by `nobody` (a file under the test's temp directory is).
  Gpsfake(std::string log, int port, std::string out_prefix, double cycle_s = 0.05)
      : log_(std::move(log)), port_(port), out_(std::move(out_prefix)), cycle_s_(cycle_s) {}

  /// Starts gpsfake; true once its gpsd listens. gpsfake waits for a client before feeding.
  bool start(double timeout_s = 30.0) {
    std::vector<std::string> argv;
    if (::geteuid() == 0) argv = {"/usr/bin/setpriv", "--reuid=nobody", "--regid=nogroup", "--clear-groups"};
    for (const std::string& a : {std::string(kGpsfake), std::string("-q"), std::string("-c"),
                                 fmt::format("{}", cycle_s_), std::string("-P"), std::to_string(port_), log_})
      argv.push_back(a);
    child_ = tools::Child(argv, fmt::format("{}.{}.out", out_, starts_), fmt::format("{}.{}.err", out_, starts_));
    ++starts_;
    return eventually(timeout_s, [&] { return tcp_listening(port_); });
  }
  /// SIGTERM (gpsfake stops its gpsd); true once the port is closed.
  bool stop(double timeout_s = 30.0) {
    child_.stop(10.0);
    return eventually(timeout_s, [&] { return !tcp_listening(port_); });
  }
  [[nodiscard]] int port() const { return port_; }

 private:
  std::string log_;
  int port_;
  std::string out_;
  double cycle_s_;
  int starts_ = 0;
  tools::Child child_;
};

}  // namespace twinspin::testing
