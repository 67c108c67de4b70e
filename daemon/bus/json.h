// One-line JSON texts of the bus messages (twinspinctl echo --json; tests parse them).
// Field names are those of idl/twinspin.idl; modes and states as words.
#pragma once

#include <string>

#include "twinspin.h"

namespace twinspin::bus {

std::string to_json(const twinspin_bus_Attitude& m);
std::string to_json(const twinspin_bus_ErrorEstimates& m);
std::string to_json(const twinspin_bus_Health& m);
std::string to_json(const twinspin_bus_SyncedSample& m);

}  // namespace twinspin::bus
