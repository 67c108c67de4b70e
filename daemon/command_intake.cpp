#include "daemon/command_intake.h"

namespace twinspin::daemon {

CommandIntake take_command(const twinspin_bus_Command& c) {
  CommandIntake in;
  in.request.name = c.name != nullptr ? c.name : "";
  in.request.has_heading = c.has_heading;
  in.request.heading = c.heading_rad;
  in.request.duration_s = c.duration_s;
  in.request.table_rate = c.table_rate;
  in.client = c.client != nullptr ? c.client : "";
  if (in.client.empty()) in.refusal = "malformed command: no client id";
  return in;
}

}  // namespace twinspin::daemon
