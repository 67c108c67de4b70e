// fusion/ allocates nothing per step: malloc is interposed in this test executable and
// counted while the estimator (smoother, error filter, attitude) processes samples.
#include <atomic>
#include <cstddef>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "fusion/twin_estimator.h"
#include "sensors/sim/rig_simulator.h"
#include "tests/support/malloc_counter.h"

namespace twinspin {
namespace {

// The paper scenario simulated up front: samples and true velocities.
struct Simulated {
  std::vector<SyncedSample> samples;
  std::vector<Vec3> velocity;
};
Simulated simulate(double duration, double still) {
  sim::SimOptions so;
  so.duration = duration;
  so.profile.still_duration = still;
  sim::RigSimulator rig(so);
  Simulated d;
  SyncedSample s;
  TruthRow t;
  while (rig.next(s, t)) {
    d.samples.push_back(s);
    d.velocity.push_back(t.v_n.value_or(Vec3::Zero()));
  }
  return d;
}

TEST(NoAllocation, EstimatorStepDoesNotAllocate) {
  // GIVEN 60 s still + 60 s of the paper's motion, simulated up front
  const std::vector<SyncedSample> samples = simulate(120.0, 60.0).samples;
  auto est = std::make_unique<TwinEstimator>();
  Estimate e;
  // (the first 70 s warm up: levelling done, filter and attitude running)
  const std::size_t warm = 7000;
  for (std::size_t k = 0; k < warm; ++k) est->process(samples[k], e);
  // WHEN the remaining samples are processed, one flagged invalid now and then, and 5 s
  // of them lost (a gap in sample time), by process() and by integrate() + update()
  g_mallocs = 0;
  g_counting = true;
  for (std::size_t k = warm; k < samples.size(); ++k) {
    if (k >= 9000 && k < 9500) continue;
    SyncedSample x = samples[k];
    if (k % 997 == 0) x.valid_b = false;
    // (the daemon's way, publish first: the two halves of process(), every other sample)
    AttitudeEstimate early;
    if (k % 2 == 0) {
      est->process(x, e);
    } else if (est->integrate(x, early)) {
      est->update(e);
    }
  }
  g_counting = false;
  // THEN nothing was allocated, and the counter itself works
  EXPECT_EQ(g_mallocs.load(), 0);
  expect_counter_works();
}

TEST(NoAllocation, GnssAidedStepDoesNotAllocate) {
  // GIVEN 20 s still + 60 s of the paper's motion with 10 Hz GNSS velocity from the truth,
  // an outage from 50 s to 60 s (aided -> autonomous -> aided), and a bank of 4 filters
  const Simulated d = simulate(80.0, 20.0);
  const std::vector<SyncedSample>& samples = d.samples;
  const std::vector<Vec3>& velocity = d.velocity;
  EstimatorOptions o;
  o.bank.size = 4;
  auto est = std::make_unique<TwinEstimator>(o);
  Estimate e;
  auto feed = [&](std::size_t k) {
    if (k % 10 == 0 && !(samples[k].t >= 50.0 && samples[k].t < 60.0)) {
      GnssFix fix;
      fix.t = samples[k].t;
      fix.v_n = velocity[k] + Vec3(0.05, -0.03, 0.0);
      fix.sigma_v = 0.1;
      est->add_gnss(fix);
    }
    est->process(samples[k], e);
  };
  const std::size_t warm = 3000;  // levelled, aided
  for (std::size_t k = 0; k < warm; ++k) feed(k);
  ASSERT_EQ(e.mode, Mode::kGnssAided);
  // WHEN the rest is processed
  g_mallocs = 0;
  g_counting = true;
  for (std::size_t k = warm; k < samples.size(); ++k) feed(k);
  g_counting = false;
  // THEN nothing was allocated, and the mode went through autonomous back to aided
  EXPECT_EQ(g_mallocs.load(), 0);
  EXPECT_EQ(e.mode, Mode::kGnssAided);
  EXPECT_GT(est->stats().gnss_used, 550u);
}

}  // namespace
}  // namespace twinspin
