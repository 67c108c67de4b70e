// The systemd notify protocol (sd_notify); every call is a no-op when not run by
// systemd (NOTIFY_SOCKET unset).
#pragma once

#include <string>

namespace twinspin::daemon::notify {

void ready(const std::string& status);
void status(const std::string& status);
void watchdog();
void stopping();
/// The watchdog interval systemd asks for, s (0 when none).
double watchdog_interval_s();

}  // namespace twinspin::daemon::notify
