// Real-time scheduling for the rig's sensor thread: SCHED_FIFO at a priority and all
// memory locked (mlockall), each where the process is permitted (the unit grants
// LimitRTPRIO and LimitMEMLOCK); what was refused is reported, not fatal.
#pragma once

#include <cstdint>
#include <string>

namespace twinspin::daemon {

struct RealtimeResult {
  bool requested = false;
  bool sched_fifo = false;     // the calling thread runs SCHED_FIFO
  bool memory_locked = false;  // mlockall(MCL_CURRENT | MCL_FUTURE) succeeded
  std::string text;            // what happened, for the start-up log
};

/// Asks for SCHED_FIFO at `priority` for the calling thread and locks the process's memory.
RealtimeResult make_realtime(int priority);

/// The Health code of a result (twinspin.idl REALTIME_*).
std::uint8_t realtime_code(const RealtimeResult& r);

}  // namespace twinspin::daemon
