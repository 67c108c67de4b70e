// Commanding twinspind from another program: one request on the command domain
// (<prefix>command, reliable and transient-local: bus::kCommandQos) and its reply
// (<prefix>command_reply, matched by client name and request id), with the client's DDS
// Security identity (dds.security.ctl_*). twinspinctl is one user; see docs/client.md.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "daemon/bus/domains.h"

namespace twinspin::client {

/// A command of daemon/README.md's table ("mode.alignment", "mode.autonomous",
/// "mode.gnss_aided", "calibrate.encoders"), SI units.
struct Command {
  std::string name;
  std::optional<double> heading;  // rad, mode.alignment: the heading to start from
  double duration_s = 0.0;        // calibrate.encoders: 0 = the daemon's default
  double table_rate = 0.0;        // rad/s, calibrate.encoders: 0 = the daemon's default
};

struct Reply {
  enum class Outcome {
    kAccepted,
    kRefused,             // the daemon said no; `reason` says why
    kUnreadableIdentity,  // the client's certificate, key or permissions cannot be read: `problems`
    kNoDaemon,            // no twinspind matched on the command domain within the timeout (or `stop`)
    kNoReply,             // matched, but no reply to this request within the timeout (or `stop` said so)
  };
  Outcome outcome = Outcome::kNoDaemon;
  std::string reason;                 // the daemon's words, control characters escaped (bus::printable)
  std::uint8_t mode = 0;              // MODE_* after the command
  std::string topic;                  // the command topic (for messages)
  std::vector<std::string> problems;  // kUnreadableIdentity: one line per file
};

/// Sends `c` as `client_name`@host:pid and waits up to timeout_s (the discovery of the
/// daemon included) for its reply. `stop` (optional) is polled every 100 ms.
Reply send_command(const bus::BusOptions& o, const Command& c, double timeout_s, const std::function<bool()>& stop = {},
                   const std::string& client_name = "twinspinctl");

}  // namespace twinspin::client
