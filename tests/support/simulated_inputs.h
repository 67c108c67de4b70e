// Error-filter inputs straight from the rig simulator (raw readings inside F, attitude
// states active with the true attitude), for tests and benchmarks of the filter and the
// grid bank below the estimator.
#pragma once

#include <cstdint>
#include <vector>

#include "fusion/error_filter.h"
#include "sensors/sim/rig_simulator.h"

namespace twinspin::testing {

/// The paper scenario for `duration` s (still for the first still_fraction of it).
inline std::vector<FilterInput> simulated_inputs(double duration, std::uint64_t seed, double still_fraction = 0.3) {
  sim::SimOptions so;
  so.seed = seed;
  so.duration = duration;
  so.profile.still_duration = still_fraction * duration;
  sim::RigSimulator rig(so);
  std::vector<FilterInput> inputs;
  SyncedSample s;
  TruthRow t;
  double t_prev = 0.0;
  while (rig.next(s, t)) {
    FilterInput in;
    in.dt = s.t - t_prev;
    t_prev = s.t;
    in.gyro.gyro_a = in.gyro.gyro_a_f = s.gyro_a;
    in.gyro.gyro_b = in.gyro.gyro_b_f = s.gyro_b;
    in.gyro.accel_a_f = s.acc_a;
    in.gyro.accel_b_f = s.acc_b;
    in.enc_a = s.enc_a;
    in.enc_b = s.enc_b;
    in.attitude_active = true;
    in.C_b_n = t.q_b_n.toRotationMatrix();
    inputs.push_back(in);
  }
  return inputs;
}

}  // namespace twinspin::testing
