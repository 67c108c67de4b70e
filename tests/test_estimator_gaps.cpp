// The estimator when samples are lost before it sees them (a gap in sample time: the
// daemon's queue dropping its oldest samples, an I2C hiccup, a FIFO overflow): no NaN,
// a still vehicle stays still, the attitude sigma covers the attitude error, the biases
// keep converging.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "fusion/twin_estimator.h"
#include "sensors/sim/rig_simulator.h"
#include "sensors/truth_state.h"
#include "tests/support/attitude_error.h"

namespace twinspin {
namespace {

using namespace state;

// Samples [first, first + count) of a run never reach the estimator.
struct Gap {
  std::size_t first = 0;
  std::size_t count = 0;
};

// `n` gaps of 1 .. max_count samples starting between samples k_from and k_to, sorted,
// at least 300 samples apart (overlapping draws are dropped).
std::vector<Gap> random_gaps(std::uint64_t seed, int n, std::size_t k_from, std::size_t k_to, std::size_t max_count) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> start(k_from, k_to), count(1, max_count);
  std::vector<Gap> gaps;
  for (int i = 0; i < n; ++i) gaps.push_back(Gap{start(rng), count(rng)});
  std::sort(gaps.begin(), gaps.end(), [](const Gap& a, const Gap& b) { return a.first < b.first; });
  std::vector<Gap> kept;
  for (const Gap& g : gaps)
    if (kept.empty() || g.first > kept.back().first + kept.back().count + 300) kept.push_back(g);
  return kept;
}

bool finite(const Estimate& e) {
  const Eigen::Vector3d eu(e.euler.heading, e.euler.pitch, e.euler.roll);
  const Eigen::Vector3d se(e.sigma_euler.heading, e.sigma_euler.pitch, e.sigma_euler.roll);
  return e.q_b_n.coeffs().allFinite() && eu.allFinite() && se.allFinite() && e.x.allFinite() && e.sigma.allFinite();
}

struct GapRun {
  std::uint64_t fed = 0;
  std::uint64_t not_finite = 0;                    // estimates with a NaN or infinity anywhere
  std::uint64_t moving_verdicts = 0;               // "moving" from the stillness detector
  std::uint64_t beyond_4_sigma = 0;                // attitude angles off by more than 4 sigma (levelled)
  double worst_sigma_ratio = 0.0;                  // the largest |error| / sigma of an angle
  double final_error = 0.0;                        // rad, the largest attitude angle error at the end
  double lost_time = 0.0;                          // s, the time the gaps took out
  std::array<double, 6> eps_error{}, eps_sigma{};  // rad/s
  EstimatorStats stats;
};

sim::SimOptions scenario(sim::ProfileKind kind, std::uint64_t seed, double duration, double still) {
  sim::SimOptions so;
  so.seed = seed;
  so.duration = duration;
  so.profile.kind = kind;
  so.profile.still_duration = still;
  return so;
}

constexpr std::array<int, 6> kEps = {kEpsA, kEpsA + 1, kEpsA + 2, kEpsB, kEpsB + 1, kEpsB + 2};

// Runs the estimator over the scenario without the gaps' samples.
GapRun run(const sim::SimOptions& so, const std::vector<Gap>& gaps) {
  sim::RigSimulator rig(so);
  TwinEstimator est;
  GapRun r;
  SyncedSample s;
  TruthRow t;
  Estimate e;
  StateVec x_true = StateVec::Zero();
  std::size_t k = 0, g = 0;
  while (rig.next(s, t)) {
    const std::size_t i = k++;
    while (g < gaps.size() && i >= gaps[g].first + gaps[g].count) ++g;
    if (g < gaps.size() && i >= gaps[g].first) {
      // (one lost sample leaves an interval of 2 nominal ones: not a gap, kGapIntervals)
      if (gaps[g].count > 1) r.lost_time += 1.0 / so.rate_hz;
      continue;
    }
    ++r.fed;
    est.process(s, e);
    if (!finite(e) || !est.bank().x().allFinite()) ++r.not_finite;
    if (est.stillness().window_full && !est.stillness().still) ++r.moving_verdicts;
    if (e.mode != Mode::kAlignment) {
      const std::array<double, 3> d = testing::attitude_errors(e, t);
      const std::array<double, 3> sig = {e.sigma_euler.heading, e.sigma_euler.pitch, e.sigma_euler.roll};
      for (int a = 0; a < 3; ++a) {
        const double ratio = std::abs(d[a]) / sig[a];
        r.worst_sigma_ratio = std::max(r.worst_sigma_ratio, std::isfinite(ratio) ? ratio : 1e9);
        if (!(ratio <= 4.0)) ++r.beyond_4_sigma;
      }
    }
    x_true = true_state(t, rig.constants());
    r.final_error = testing::max_attitude_error(e, t);
  }
  const FilterMat P = est.bank().covariance();
  for (int a = 0; a < 6; ++a) {
    r.eps_error[a] = est.bank().x()(kEps[a]) - x_true(kEps[a]);
    r.eps_sigma[a] = std::sqrt(P(kEps[a], kEps[a]));
  }
  r.stats = est.stats();
  return r;
}

// `without`: the same run without the gaps.
void expect_honest(const GapRun& r, const std::vector<Gap>& gaps, const GapRun& without) {
  EXPECT_EQ(r.not_finite, 0u);
  EXPECT_EQ(r.beyond_4_sigma, 0u) << "worst |error| / sigma " << r.worst_sigma_ratio;
  // Every gap of 2 samples or more is counted with the time it took out (the sample after
  // it would have had one nominal interval anyway).
  const auto n_gaps =
      static_cast<std::uint64_t>(std::count_if(gaps.begin(), gaps.end(), [](const Gap& g) { return g.count > 1; }));
  EXPECT_EQ(r.stats.gaps, n_gaps);
  EXPECT_NEAR(r.stats.gap_time, r.lost_time, 1e-6);
  EXPECT_EQ(r.stats.samples, r.fed);
  // The biases end within 3 sigma of the truth, their sigma near the run without gaps.
  for (int a = 0; a < 6; ++a) {
    EXPECT_LT(std::abs(r.eps_error[a]), 3.0 * r.eps_sigma[a] + 1e-6) << names()[kEps[a]];
    EXPECT_LT(r.eps_sigma[a], 1.3 * without.eps_sigma[a]) << names()[kEps[a]];
  }
}

class StillWithGaps : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(StillWithGaps, StaysStillHonestAndFinite) {
  // GIVEN a still vehicle for 400 s, tables turning, and six gaps of 1 .. 2000 samples
  // (up to 20 s) from 5 s on (some during the levelling)
  const std::uint64_t seed = GetParam();
  const sim::SimOptions so = scenario(sim::ProfileKind::kStill, seed, 400.0, 400.0);
  const std::vector<Gap> gaps = random_gaps(seed + 100, 6, 500, 36000, 2000);
  // WHEN the estimator runs with and without the gaps
  const GapRun with = run(so, gaps);
  const GapRun without = run(so, {});
  // THEN nothing is NaN, the vehicle is never taken for moving, the attitude stays within
  // 4 sigma and near the run without gaps, and the biases converge
  EXPECT_EQ(with.moving_verdicts, 0u);
  EXPECT_EQ(without.moving_verdicts, 0u);
  expect_honest(with, gaps, without);
  EXPECT_LT(with.final_error, without.final_error + 0.1 * kDeg);
}

INSTANTIATE_TEST_SUITE_P(Seeds, StillWithGaps, ::testing::Values(3u, 4u, 5u));

class PaperWithGaps : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(PaperWithGaps, LongGapsHonestAndFinite) {
  // GIVEN 60 s still + 240 s of the paper's motion, five gaps of 1 .. 2000 samples, in
  // the still part and in the motion
  const std::uint64_t seed = GetParam();
  const sim::SimOptions so = scenario(sim::ProfileKind::kPaper, seed, 300.0, 60.0);
  const std::vector<Gap> gaps = random_gaps(seed + 200, 5, 1500, 27000, 2000);
  // WHEN the estimator runs with and without them
  const GapRun with = run(so, gaps);
  const GapRun without = run(so, {});
  // THEN nothing is NaN, the attitude error stays within 4 sigma, the biases converge
  expect_honest(with, gaps, without);
}

TEST_P(PaperWithGaps, ShortGapsCostLittle) {
  // GIVEN the same run with ten short gaps (1 .. 10 samples) in the motion
  const std::uint64_t seed = GetParam();
  const sim::SimOptions so = scenario(sim::ProfileKind::kPaper, seed, 300.0, 60.0);
  const std::vector<Gap> gaps = random_gaps(seed + 300, 10, 7000, 29000, 10);
  // WHEN the estimator runs with and without them
  const GapRun with = run(so, gaps);
  const GapRun without = run(so, {});
  // THEN the attitude is honest and ends near the run without gaps
  expect_honest(with, gaps, without);
  EXPECT_EQ(without.beyond_4_sigma, 0u);
  // (measured: 0.03 .. 0.11 deg more after ten gaps of up to 0.1 s at ~5 deg/s)
  EXPECT_LT(with.final_error, without.final_error + 0.2 * kDeg);
}

INSTANTIATE_TEST_SUITE_P(Seeds, PaperWithGaps, ::testing::Values(6u, 7u, 8u));

}  // namespace
}  // namespace twinspin
