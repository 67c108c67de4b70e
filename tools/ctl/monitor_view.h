// The live view of `twinspinctl monitor`: the newest Attitude, ErrorEstimates and Health
// drawn as a block of lines for a terminal (redrawn in place, health flags in colour) or
// as one plain line per update for a pipe or a log.
#pragma once

#include <optional>
#include <string>

#include "twinspin.h"  // the bus types (idl/twinspin.idl)

namespace twinspin::ctl {

/// The newest message of each stream.
struct Latest {
  std::optional<twinspin_bus_Attitude> attitude;
  std::optional<twinspin_bus_ErrorEstimates> estimates;
  std::optional<twinspin_bus_Health> health;
  std::string transports;  // how this subscriber's readers receive
};

/// What the view shows besides the messages.
struct MonitorHeader {
  int domain_id = 0;
  std::string topic_prefix;
};

/// The block for a terminal: cursor home, each line cleared to its end, the rest of the
/// screen cleared (no scrolling, no flicker); states in colour (ANSI SGR): ok green,
/// degraded or waiting yellow, lost, failed or stopped red.
std::string monitor_screen(const MonitorHeader& h, const Latest& l);

/// One plain line (no escape sequences, no newline) with the same fields, for a pipe.
std::string monitor_line(const Latest& l);

}  // namespace twinspin::ctl
