// The rig of a configuration (sensors.backend: hardware | emulated) as the RigHardware the
// rig backends share: the rig's devices (errors name the device and what is missing), or
// the emulated rig moved by the simulator's scenario (sim:) with the emulated: section's
// table start angles and fault schedule.
#pragma once

#include <memory>

#include <spdlog/logger.h>

#include "daemon/config.h"
#include "daemon/rig_backend.h"

namespace twinspin::daemon {

std::shared_ptr<RigHardware> open_rig(const DaemonConfig& c, std::shared_ptr<spdlog::logger> log);

}  // namespace twinspin::daemon
