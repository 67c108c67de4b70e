// The true value of the filter's 27 states (MODEL.md §5) at one truth row.
#pragma once

#include "fusion/state_layout.h"
#include "sensors/truth_types.h"

namespace twinspin {

/// x = [phi_a, phi_b, cs(C_A), eps_A, cs(C_B), eps_B, delta] from a truth row and the
/// constant errors (C in the filter's meaning, DATA-FORMATS.md).
StateVec true_state(const TruthRow& t, const TruthConstants& c);

}  // namespace twinspin
