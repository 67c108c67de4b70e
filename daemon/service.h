// twinspind's life cycle: build the bus and the backends, start the motor, fusion and
// sensor threads, notify systemd, watch the threads, and shut down in order on SIGTERM
// or SIGINT (stop the tables, stop the sensors, flush the fusion queue, close DDS).
#pragma once

#include <atomic>

#include "daemon/config.h"

namespace twinspin::daemon {

/// Set by the signal handlers (lock-free atomics are async-signal-safe).
struct Signals {
  std::atomic<int> terminate{0};  // the signal number of SIGTERM/SIGINT
  std::atomic<int> sender{0};     // the pid that sent it (0: the kernel, a terminal)
  std::atomic<bool> hangup{false};
};

/// Exit status when the shared-memory bus went away under the daemon (RouDi stopped: it
/// SIGTERMs its clients; or it died): the service manager restarts twinspind (systemd's
/// Restart=on-failure), which then runs on UDP until RouDi is back.
inline constexpr int kExitBusLost = 3;

/// Installs handlers for SIGTERM, SIGINT and SIGHUP that set the flags of `signals`.
void install_signal_handlers(Signals& signals);

/// Runs the daemon until a termination signal or the end of the sensor data.
/// Returns the exit code: 0 after a clean shutdown, 1 after a failure (logged), 2 when
/// the log file cannot be opened, kExitBusLost when RouDi went away.
int run_service(const DaemonConfig& config, Signals& signals);

}  // namespace twinspin::daemon
