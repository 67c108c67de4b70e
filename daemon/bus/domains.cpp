#include "daemon/bus/domains.h"

namespace twinspin::bus {

TransportDecision decide_transport(const TransportOptions& o) {
  TransportDecision d;
  if (o.shared_memory == SharedMemory::kOff) return d;
  if (roudi_running()) {
    d.shared_memory = true;
    return d;
  }
  if (o.shared_memory == SharedMemory::kOn) {
    throw DdsError(std::string("dds.shared_memory is on but RouDi is not running (no listener on ") + kRoudiSocket +
                   "): start iox-roudi (twinspin-roudi.service) or set dds.shared_memory: auto");
  }
  d.warning = std::string("RouDi is not running (no listener on ") + kRoudiSocket +
              "): the data topics use UDP on loopback instead of shared memory";
  return d;
}

DataDomain::DataDomain(const BusOptions& o, bool shared_memory)
    : shared_memory_(shared_memory),
      domain_(o.domain_id, domain_xml(o.transport, shared_memory)),
      participant_(domain_),
      names(o.topic_prefix),
      attitude(participant_, twinspin_bus_Attitude_desc, names.attitude),
      estimates(participant_, twinspin_bus_ErrorEstimates_desc, names.estimates),
      health(participant_, twinspin_bus_Health_desc, names.health),
      samples(participant_, twinspin_bus_SyncedSample_desc, names.samples),
      fixes(participant_, twinspin_bus_GnssSample_desc, names.fixes),
      ros_imu(participant_, sensor_msgs_msg_dds__Imu__desc, names.ros_imu),
      ros_diagnostics(participant_, diagnostic_msgs_msg_dds__DiagnosticArray__desc, names.ros_diagnostics) {}

CommandDomain::CommandDomain(const BusOptions& o, const Identity& who)
    : domain_(o.command_domain_id,
              domain_xml(o.transport, false, o.security.enabled ? security_xml(o.security, who) : "")),
      participant_(domain_),
      names(o.topic_prefix) {}

const Topic& CommandDomain::topic(std::unique_ptr<Topic>& t, const dds_topic_descriptor_t& type,
                                  const std::string& name) const {
  if (!t) t = std::make_unique<Topic>(participant_, type, name);
  return *t;
}

}  // namespace twinspin::bus
