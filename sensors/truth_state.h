// The true value of the filter's model states (MODEL.md §5, §11) at one truth row.
#pragma once

#include "fusion/state_layout.h"
#include "sensors/truth_types.h"

namespace twinspin {

/// x = [phi_a, phi_b, cs(C_A), eps_A, cs(C_B), eps_B, delta, cs(G_A), cs(G_B), tau_b] from
/// a truth row and the constant errors (C and G in the filter's meaning: DATA-FORMATS.md,
/// fusion/rate_model.h; G and tau zero where not simulated).
StateVec true_state(const TruthRow& t, const TruthConstants& c);

}  // namespace twinspin
