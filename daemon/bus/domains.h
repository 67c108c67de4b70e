// The two DDS domains of the bus, shared by twinspind, twinspinctl and tests.
//
//  * The data domain (dds.domain_id): Attitude, ErrorEstimates, Health, SyncedSample,
//    GnssFix. Shared memory when RouDi runs (dds.shared_memory auto/on), else UDP.
//  * The command domain (dds.command_domain_id): Command, CommandReply. Never shared
//    memory: a domain configuration of its own without <SharedMemory>, so DDS Security
//    can be added there later by adding a <Security> block to that configuration only.
#pragma once

#include <string>

#include "daemon/bus/dds.h"
#include "daemon/bus/messages.h"
#include "daemon/bus/transport.h"

namespace twinspin::bus {

struct BusOptions {
  int domain_id = 0;
  int command_domain_id = 1;
  std::string topic_prefix = "twinspin/";
  TransportOptions transport;
};

/// Whether the data domain uses shared memory, and a warning when it falls back.
struct TransportDecision {
  bool shared_memory = false;
  std::string warning;  // "" when nothing to say
};

/// kOff: UDP. kAuto: shared memory when RouDi runs, else UDP with a warning. kOn: shared
/// memory, DdsError when RouDi is not running (never the 60 s block and abort).
TransportDecision decide_transport(const TransportOptions& options);

class DataDomain {
 public:
  DataDomain(const BusOptions& options, bool shared_memory);
  [[nodiscard]] const Participant& participant() const { return participant_; }
  [[nodiscard]] bool shared_memory() const { return shared_memory_; }

 private:
  bool shared_memory_;
  Domain domain_;
  Participant participant_;

 public:
  const TopicNames names;
  const Topic attitude, estimates, health, samples, gnss;
};

class CommandDomain {
 public:
  explicit CommandDomain(const BusOptions& options);
  [[nodiscard]] const Participant& participant() const { return participant_; }

 private:
  Domain domain_;
  Participant participant_;

 public:
  const TopicNames names;
  const Topic command, reply;
};

}  // namespace twinspin::bus
