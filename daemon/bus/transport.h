// Which transport the bus uses, and the Cyclone XML for it.
//
// Shared memory (iceoryx) needs a running RouDi: with shared memory enabled and no RouDi,
// Cyclone 0.10.2 blocks ~60 s in dds_create_participant and then aborts the process. So
// RouDi is probed first (roudi_running) and, when absent, the data domain goes over UDP
// on loopback instead. The command domain never uses shared memory (DDS Security does not
// cover it, and its types carry strings).
#pragma once

#include <string>
#include <vector>

namespace twinspin::bus {

/// RouDi's IPC channel: a Unix datagram socket (iceoryx 2.0.3, measured here).
inline constexpr const char* kRoudiSocket = "/tmp/roudi";

/// True when a RouDi process listens on its socket. A RouDi that was SIGKILLed leaves
/// /dev/shm/iceoryx_mgmt and the socket file behind; connecting tells a live RouDi
/// (connect succeeds) from a stale file (ECONNREFUSED).
bool roudi_running(const std::string& socket_path = kRoudiSocket);

enum class SharedMemory { kAuto, kOn, kOff };

struct TransportOptions {
  SharedMemory shared_memory = SharedMemory::kAuto;
  std::string interface = "lo";                 // network interface, "" = Cyclone's choice
  std::vector<std::string> peers{"127.0.0.1"};  // unicast discovery peers (lo has no multicast)
  bool multicast = false;
  int max_participants = 20;  // MaxAutoParticipantIndex: processes per domain on one host
};

/// The Cyclone XML of a domain with or without shared memory; `security` is a <Security>
/// element (security.h security_xml) or "".
std::string domain_xml(const TransportOptions& options, bool shared_memory, const std::string& security = "");

}  // namespace twinspin::bus
