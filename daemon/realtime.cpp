#include "daemon/realtime.h"

#include <cerrno>
#include <cstring>

#include <fmt/format.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include "twinspin.h"

namespace twinspin::daemon {

RealtimeResult make_realtime(int priority) {
  RealtimeResult r;
  r.requested = true;
  sched_param sp{};
  sp.sched_priority = priority;
  const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  r.sched_fifo = e == 0;
  const std::string sched = r.sched_fifo ? fmt::format("SCHED_FIFO priority {}", priority)
                                         : fmt::format(
                                               "SCHED_FIFO priority {} refused ({}): needs LimitRTPRIO or "
                                               "CAP_SYS_NICE, and RestrictRealtime off",
                                               priority, std::strerror(e));
  r.memory_locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
  const std::string lock = r.memory_locked ? std::string("memory locked")
                                           : fmt::format(
                                                 "mlockall refused ({}): needs LimitMEMLOCK=infinity or "
                                                 "CAP_IPC_LOCK",
                                                 std::strerror(errno));
  r.text = sched + "; " + lock;
  return r;
}

std::uint8_t realtime_code(const RealtimeResult& r) {
  if (!r.requested) return twinspin_bus_REALTIME_NOT_REQUESTED;
  if (r.sched_fifo && r.memory_locked) return twinspin_bus_REALTIME_ON;
  if (r.sched_fifo) return twinspin_bus_REALTIME_MLOCK_REFUSED;
  if (r.memory_locked) return twinspin_bus_REALTIME_SCHED_REFUSED;
  return twinspin_bus_REALTIME_REFUSED;
}

}  // namespace twinspin::daemon
