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
  std::atomic<bool> hangup{false};
};

/// Installs handlers for SIGTERM, SIGINT and SIGHUP that set the flags of `signals`.
void install_signal_handlers(Signals& signals);

/// Runs the daemon until a termination signal or the end of the sensor data.
/// Returns the exit code: 0 after a clean shutdown, 1 after a failure (logged).
int run_service(const DaemonConfig& config, Signals& signals);

}  // namespace twinspin::daemon
