// A real gpsd for tests: gpsfake (Debian gpsd-clients) starts a private gpsd on a free
// TCP port of the loopback and feeds it an NMEA log through a pseudo-terminal, one
// sentence per `cycle_s`, repeating the log until stopped. Run as root (CI), gpsfake and
// its gpsd run as `nobody` (setpriv): the tests never run gpsd privileged. SIGTERM to
// gpsfake stops its gpsd too (a gpsd restart = stop() then start() on the same port).
// Tests run in parallel: a port is this gpsfake's only once its gpsd holds the listening
// socket (/proc), not merely when something answers there.
#pragma once

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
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

/// The inodes of the TCP sockets listening on `port` (IPv4 and IPv6, /proc/net/tcp{,6}).
inline std::vector<std::string> listening_socket_inodes(int port) {
  std::vector<std::string> inodes;
  for (const char* table : {"/proc/net/tcp", "/proc/net/tcp6"}) {
    std::ifstream in(table);
    std::string line;
    std::getline(in, line);  // the header
    while (std::getline(in, line)) {
      std::istringstream f(line);
      std::string slot, local, remote, state, queues, timer, retransmits, uid, timeout, inode;
      if (!(f >> slot >> local >> remote >> state >> queues >> timer >> retransmits >> uid >> timeout >> inode))
        continue;
      const std::size_t colon = local.rfind(':');
      if (state != "0A" || colon == std::string::npos) continue;  // 0A: LISTEN
      if (std::stoi(local.substr(colon + 1), nullptr, 16) == port) inodes.push_back(inode);
    }
  }
  return inodes;
}

/// True when a child process of `parent` holds one of the sockets `inodes`.
inline bool child_holds_socket(pid_t parent, const std::vector<std::string>& inodes) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (const fs::directory_entry& proc : fs::directory_iterator("/proc", ec)) {
    const std::string pid = proc.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat_file(proc.path() / "stat");
    std::string stat;
    std::getline(stat_file, stat);
    const std::size_t paren = stat.rfind(')');  // the command name may hold spaces
    if (paren == std::string::npos) continue;
    std::istringstream rest(stat.substr(paren + 1));
    std::string state;
    long ppid = 0;
    if (!(rest >> state >> ppid) || ppid != parent) continue;
    for (const fs::directory_entry& fd : fs::directory_iterator(proc.path() / "fd", ec)) {
      const std::string target = fs::read_symlink(fd.path(), ec).string();
      for (const std::string& inode : inodes)
        if (target == "socket:[" + inode + "]") return true;
    }
  }
  return false;
}

class Gpsfake {
 public:
  /// `log` must be readable by `nobody` (a file under the test's temp directory is).
  Gpsfake(std::string log, std::string out_prefix, double cycle_s = 0.05)
      : log_(std::move(log)), out_(std::move(out_prefix)), cycle_s_(cycle_s) {}

  /// Starts gpsfake; true once its own gpsd listens on port(). gpsfake waits for a client
  /// before feeding. The first start takes a free port of the kernel's and makes sure that
  /// the listener there is this gpsfake's gpsd: another test's gpsd may have been given the
  /// same port a moment earlier (ours then fails to bind while theirs answers), so a port
  /// held by anyone else is given up for a new one. Later starts (a gpsd restart) use the
  /// same port, which the daemon under test was configured with.
  bool start(double timeout_s = 30.0) {
    const int attempts = port_ == 0 ? 5 : 1;
    for (int attempt = 0; attempt < attempts; ++attempt) {
      const int port = port_ != 0 ? port_ : free_tcp_port();
      if (port == 0) return false;
      spawn(port);
      bool ours = false, taken = false;
      const auto spawned = std::chrono::steady_clock::now();
      eventually(timeout_s, [&] {
        const std::vector<std::string> inodes = listening_socket_inodes(port);
        ours = !inodes.empty() && child_holds_socket(child_.pid(), inodes);
        // Someone else listens there and ours is gone, or has had ample time to bind.
        taken = !ours && !inodes.empty() &&
                (!child_.running() || std::chrono::steady_clock::now() - spawned > std::chrono::seconds(10));
        return ours || taken;
      });
      if (ours) {
        port_ = port;
        return true;
      }
      child_.stop(10.0);
      if (!taken) return false;  // nobody listens: gpsfake's own output says why (output())
    }
    return false;
  }
  /// SIGTERM (gpsfake stops its gpsd); true once the port is closed.
  bool stop(double timeout_s = 30.0) {
    child_.stop(10.0);
    return eventually(timeout_s, [&] { return !tcp_listening(port_); });
  }
  /// The port of its gpsd (0 before the first successful start).
  [[nodiscard]] int port() const { return port_; }
  /// What a failing test prints: whether gpsfake runs and whether its gpsd holds the port,
  /// then gpsfake's stderr of the last start.
  [[nodiscard]] std::string diagnosis() {
    const bool running = child_.running();
    const std::vector<std::string> inodes = listening_socket_inodes(port_);
    const bool ours = running && !inodes.empty() && child_holds_socket(child_.pid(), inodes);
    std::ifstream err(err_path());
    std::stringstream text;
    text << err.rdbuf();
    return fmt::format("gpsfake {}; port {}: {}; gpsfake's stderr ({}):\n{}", running ? "running" : "exited", port_,
                       inodes.empty() ? "nobody listens" : (ours ? "its gpsd listens" : "another process listens"),
                       err_path(), text.str());
  }

 private:
  void spawn(int port) {
    std::vector<std::string> argv;
    if (::geteuid() == 0) argv = {"/usr/bin/setpriv", "--reuid=nobody", "--regid=nogroup", "--clear-groups"};
    for (const std::string& a : {std::string(kGpsfake), std::string("-q"), std::string("-c"),
                                 fmt::format("{}", cycle_s_), std::string("-P"), std::to_string(port), log_})
      argv.push_back(a);
    ++starts_;
    child_ = tools::Child(argv, fmt::format("{}.{}.out", out_, starts_), err_path());
  }
  [[nodiscard]] std::string err_path() const { return fmt::format("{}.{}.err", out_, starts_); }

  std::string log_;
  std::string out_;
  double cycle_s_;
  int port_ = 0;
  int starts_ = 0;
  tools::Child child_;
};

}  // namespace twinspin::testing
