// Two estimators over the same simulated samples (an option on in one, off in the other).
#pragma once

#include <gtest/gtest.h>

#include "fusion/twin_estimator.h"
#include "sensors/sim/rig_simulator.h"
#include "sensors/truth_state.h"

namespace twinspin::testing {

/// Feeds every sample of the simulation so to a and b, then calls
/// each(sample, truth, estimate of a, estimate of b); ea, eb hold the last estimates.
template <class Each>
void run_pair(const sim::SimOptions& so, TwinEstimator& a, TwinEstimator& b, Estimate& ea, Estimate& eb, TruthRow& t,
              Each&& each) {
  sim::RigSimulator rig(so);
  SyncedSample s;
  while (rig.next(s, t)) {
    ASSERT_TRUE(a.process(s, ea));
    ASSERT_TRUE(b.process(s, eb));
    each(s, t, ea, eb);
  }
}

}  // namespace twinspin::testing
