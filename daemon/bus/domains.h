// The two DDS domains of the bus, shared by twinspind, twinspinctl and tests.
//
//  * The data domain (dds.domain_id): Attitude, ErrorEstimates, Health, SyncedSample.
//    Shared memory when RouDi runs (dds.shared_memory auto/on), else UDP. Anyone on the
//    host may read it; nothing the daemon acts on comes from it.
//  * The command domain (dds.command_domain_id): Command, CommandReply, GnssFix. Never
//    shared memory (which DDS Security does not cover), and with dds.security on, only
//    participants with a certificate of the configured CA join it, and each identity
//    publishes only what its signed permissions allow (tools/make-dds-certs.sh).
#pragma once

#include <memory>
#include <string>

#include "daemon/bus/dds.h"
#include "daemon/bus/messages.h"
#include "daemon/bus/ros_diagnostics.h"
#include "daemon/bus/ros_imu.h"
#include "daemon/bus/security.h"
#include "daemon/bus/transport.h"

namespace twinspin::bus {

struct BusOptions {
  int domain_id = 0;
  int command_domain_id = 1;
  std::string topic_prefix = "twinspin/";
  TransportOptions transport;
  SecurityOptions security;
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
  const Topic attitude, estimates, health, samples, fixes;  // fixes: GnssSample
  /// sensor_msgs/msg/Imu for ROS 2 (ros_imu.h): a string in the type, so never shared memory.
  const Topic ros_imu;
  /// diagnostic_msgs/msg/DiagnosticArray for ROS 2's /diagnostics (ros_diagnostics.h).
  const Topic ros_diagnostics;
};

class CommandDomain {
 public:
  /// Joins as `who` (options.security.daemon, .ctl, or another identity) when
  /// options.security.enabled; a plain participant otherwise.
  CommandDomain(const BusOptions& options, const Identity& who);
  [[nodiscard]] const Participant& participant() const { return participant_; }
  // The topics, made on first use: with access control, a participant may only make the
  // topics its permissions let it publish or subscribe. Not for concurrent first use.
  [[nodiscard]] const Topic& command() const { return topic(command_, twinspin_bus_Command_desc, names.command); }
  [[nodiscard]] const Topic& reply() const { return topic(reply_, twinspin_bus_CommandReply_desc, names.reply); }
  [[nodiscard]] const Topic& gnss() const { return topic(gnss_, twinspin_bus_GnssFix_desc, names.gnss); }

 private:
  const Topic& topic(std::unique_ptr<Topic>& t, const dds_topic_descriptor_t& type, const std::string& name) const;
  Domain domain_;
  Participant participant_;
  mutable std::unique_ptr<Topic> command_, reply_, gnss_;

 public:
  const TopicNames names;
};

}  // namespace twinspin::bus
