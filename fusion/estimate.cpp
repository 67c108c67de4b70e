#include "fusion/estimate.h"

namespace twinspin {

std::string_view mode_name(Mode m) {
  switch (m) {
    case Mode::kAlignment: return "alignment";
    case Mode::kAutonomous: return "autonomous";
    case Mode::kGnssAided: return "gnss_aided";
  }
  return "unknown";
}

}  // namespace twinspin
