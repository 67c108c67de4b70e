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

std::string_view bank_status_name(BankStatus s) {
  switch (s) {
    case BankStatus::kSingle: return "single";
    case BankStatus::kConverging: return "converging";
    case BankStatus::kLocked: return "locked";
    case BankStatus::kReset: return "reset";
  }
  return "unknown";
}

}  // namespace twinspin
