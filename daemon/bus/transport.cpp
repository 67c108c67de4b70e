#include "daemon/bus/transport.h"

#include <cstring>

#include <fmt/format.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

namespace twinspin::bus {

bool roudi_running(const std::string& socket_path) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (socket_path.size() >= sizeof(addr.sun_path)) return false;
  std::memcpy(addr.sun_path, socket_path.c_str(), socket_path.size() + 1);
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  // NOLINTNEXTLINE(cppcoreguidelines-pro-type-reinterpret-cast): the sockets API takes sockaddr*
  const bool alive = ::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) == 0;
  ::close(fd);
  return alive;
}

std::string domain_xml(const TransportOptions& o, bool shared_memory, const std::string& security) {
  std::string xml = R"(<CycloneDDS xmlns="https://cdds.io/config"><Domain Id="any"><General>)";
  if (!o.interface.empty())
    xml += fmt::format(R"(<Interfaces><NetworkInterface name="{}"/></Interfaces>)", o.interface);
  xml += fmt::format("<AllowMulticast>{}</AllowMulticast></General>", o.multicast ? "true" : "false");
  xml += fmt::format(
      "<Discovery><ParticipantIndex>auto</ParticipantIndex>"
      "<MaxAutoParticipantIndex>{}</MaxAutoParticipantIndex>",
      o.max_participants);
  if (!o.peers.empty()) {
    xml += "<Peers>";
    for (const auto& p : o.peers) xml += fmt::format(R"(<Peer address="{}"/>)", p);
    xml += "</Peers>";
  }
  xml += "</Discovery>";
  if (shared_memory) xml += "<SharedMemory><Enable>true</Enable><LogLevel>warn</LogLevel></SharedMemory>";
  xml += security;
  xml += "</Domain></CycloneDDS>";
  return xml;
}

}  // namespace twinspin::bus
