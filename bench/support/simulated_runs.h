// Helpers shared by the accuracy benchmarks: a simulation held in memory, and a pool of
// worker threads over Monte Carlo seeds with a progress line on a terminal.
#pragma once

#include <cmath>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "fusion/estimate.h"
#include "fusion/synced_sample.h"
#include "sensors/sim/rig_simulator.h"
#include "sensors/truth_types.h"
#include "tools/lib/progress.h"

namespace twinspin::bench {

struct SimulatedRun {
  std::vector<SyncedSample> samples;
  std::vector<TruthRow> truth;
  TruthConstants constants;
};

inline SimulatedRun simulate(const sim::SimOptions& o) {
  sim::RigSimulator rig(o);
  SimulatedRun d;
  d.samples.reserve(rig.sample_count());
  d.truth.reserve(rig.sample_count());
  SyncedSample s;
  TruthRow t;
  while (rig.next(s, t)) {
    d.samples.push_back(s);
    d.truth.push_back(t);
  }
  d.constants = rig.constants();
  return d;
}

/// Adds the squared errors of the six bias estimates (eps_A, eps_B) against the truth
/// row to sums[0..6), (rad/s)^2.
inline void add_bias_errors(const Estimate& e, const TruthRow& tr, double (&sums)[6]) {
  for (int i = 0; i < 3; ++i) {
    sums[i] += std::pow(e.x(state::kEpsA + i) - tr.bias_a(i), 2);
    sums[3 + i] += std::pow(e.x(state::kEpsB + i) - tr.bias_b(i), 2);
  }
}

/// Calls work(seed_index) for seed_index = 0..seeds-1 on `threads` threads, with a
/// progress line named `name` (on a terminal only).
inline void for_each_seed(int seeds, int threads, const char* name, const std::function<void(int)>& work) {
  std::mutex mu;
  int next_seed = 0, done = 0;
  tools::Progress progress(name, seeds);
  auto worker = [&] {
    for (;;) {
      int seed = 0;
      {
        std::lock_guard lock(mu);
        if (next_seed >= seeds) return;
        seed = next_seed++;
      }
      work(seed);
      std::lock_guard lock(mu);
      progress.update(++done);
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(threads));
  for (int i = 0; i < threads; ++i) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  progress.finish();
}

}  // namespace twinspin::bench
