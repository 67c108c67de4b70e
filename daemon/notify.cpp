#include "daemon/notify.h"

#include <cstdint>

#include <systemd/sd-daemon.h>

namespace twinspin::daemon::notify {

void ready(const std::string& s) { sd_notifyf(0, "READY=1\nSTATUS=%s", s.c_str()); }
void status(const std::string& s) { sd_notifyf(0, "STATUS=%s", s.c_str()); }
void watchdog() { sd_notify(0, "WATCHDOG=1"); }
void stopping() { sd_notify(0, "STOPPING=1"); }

double watchdog_interval_s() {
  std::uint64_t usec = 0;
  return sd_watchdog_enabled(0, &usec) > 0 ? static_cast<double>(usec) * 1e-6 : 0.0;
}

}  // namespace twinspin::daemon::notify
