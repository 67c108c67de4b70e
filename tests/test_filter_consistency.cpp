// The error filter on the simulator against truth (MODEL.md §5): convergence on a still
// base, unobservable states held at their prior, Monte Carlo NEES and NIS against the
// 95 % chi-square bounds.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include "fusion/twin_estimator.h"
#include "sensors/sim/rig_simulator.h"
#include "sensors/truth_state.h"
#include "tests/support/consistency.h"

namespace twinspin {
namespace {

using namespace state;
using testing::run;

struct StillRun {
  StateVec x_end, x_true;
  StateMat P_end, P0;
};

// A vehicle at rest for 600 s with both tables turning (the still part of MODEL.md §10).
StillRun still_run(double smoothing_half_window) {
  sim::SimOptions so;
  so.seed = 3;
  so.duration = 600.0;
  so.profile.kind = sim::ProfileKind::kStill;
  EstimatorOptions eo;
  eo.smoothing_half_window = smoothing_half_window;
  StillRun r;
  r.P0 = ErrorFilter(eo.filter).initial_covariance().topLeftCorner<kN, kN>();
  run(so, eo, [&](const TwinEstimator& est, const TruthRow& tr, const TruthConstants& c) {
    r.x_end = est.bank().model_state();
    r.P_end = est.bank().covariance().topLeftCorner<kN, kN>();
    r.x_true = true_state(tr, c);
  });
  return r;
}

// The states that a still base cannot observe (only Earth rate, 7e-5 rad/s, acts on them).
const std::vector<int> kUnobservableStill = {c_index(kCA, 0, 0), c_index(kCA, 2, 2), c_index(kCA, 0, 2),
                                             c_index(kCA, 2, 0), c_index(kCB, 1, 1), c_index(kCB, 2, 2),
                                             c_index(kCB, 1, 2), c_index(kCB, 2, 1), kDelta};

TEST(FilterConsistency, StillBaseBiasesConvergeUnobservableStatesStayAtPrior) {
  // GIVEN a still base, WHEN the filter runs with smoothed readings inside F
  const StillRun r = still_run(EstimatorOptions{}.smoothing_half_window);
  // THEN the biases converge to within 3 sigma, sigma far below the prior
  for (int i : {kEpsA, kEpsA + 1, kEpsA + 2, kEpsB, kEpsB + 1, kEpsB + 2}) {
    const double sigma = std::sqrt(r.P_end(i, i));
    EXPECT_LT(sigma, 0.25 * std::sqrt(r.P0(i, i))) << names()[i];
    EXPECT_LT(std::abs(r.x_end(i) - r.x_true(i)), 3.0 * sigma) << names()[i];
  }
  // the rotation-axis scale errors and the misalignments against the rotation axis too
  for (int i : {c_index(kCA, 1, 1), c_index(kCB, 0, 0), c_index(kCA, 0, 1), c_index(kCA, 2, 1), c_index(kCB, 1, 0),
                c_index(kCB, 2, 0)}) {
    const double sigma = std::sqrt(r.P_end(i, i));
    EXPECT_LT(sigma, 0.5 * std::sqrt(r.P0(i, i))) << names()[i];
    EXPECT_LT(std::abs(r.x_end(i) - r.x_true(i)), 3.0 * sigma) << names()[i];
  }
  // and the unobservable states stay at their prior: sigma close to the prior, and the
  // estimate moves no further than the information gained allows (an estimate whose
  // variance fell from s0^2 to s^2 has the variance s0^2 - s^2 itself) plus a fifth of
  // the prior sigma: smoothed readings remove the errors-in-variables drift of raw
  // readings (next test: several prior sigma) but a remainder of up to 0.18 s0 in 600 s
  // was measured (ca_33, seed 3).
  for (int i : kUnobservableStill) {
    const double sigma0 = std::sqrt(r.P0(i, i)), sigma = std::sqrt(r.P_end(i, i));
    EXPECT_GT(sigma, 0.8 * sigma0) << names()[i];
    EXPECT_LT(std::abs(r.x_end(i)), 3.0 * std::sqrt(sigma0 * sigma0 - sigma * sigma) + 0.2 * sigma0) << names()[i];
    EXPECT_LT(std::abs(r.x_end(i) - r.x_true(i)), 3.0 * sigma) << names()[i];
  }
}

TEST(FilterConsistency, RawReadingsInsideFMakeUnobservableStatesWander) {
  // MODEL.md §5 "Noisy readings inside F": the same run with raw readings in F.
  const StillRun r = still_run(0.0);
  double worst = 0.0;
  for (int i : kUnobservableStill) worst = std::max(worst, std::abs(r.x_end(i)) / std::sqrt(r.P0(i, i)));
  std::printf("raw readings in F: worst unobservable state at %.2f prior sigma after 600 s\n", worst);
  EXPECT_GT(worst, 1.0);
}

TEST(FilterConsistency, MonteCarloNeesAndNisWithinChiSquareBounds) {
  // GIVEN 20 seeded runs of 60 s still + 240 s of the paper's motion
  constexpr int kRuns = 20;
  const std::vector<double> snapshots = {50.0, 100.0, 200.0, 299.0};
  std::vector<double> nees_sum(snapshots.size(), 0.0);
  double nis_sum = 0.0;
  double nis_n = 0.0;
  for (int run_i = 0; run_i < kRuns; ++run_i) {
    sim::SimOptions so;
    so.seed = 100 + static_cast<std::uint64_t>(run_i);
    so.duration = 300.0;
    so.profile.still_duration = 60.0;
    EstimatorOptions eo;
    eo.filter.rig_errors = false;  // the thesis' 27 states on its model (tests/test_filter_rig_errors.cpp: §11)
    std::size_t next = 0;
    run(so, eo, [&](const TwinEstimator& est, const TruthRow& tr, const TruthConstants& c) {
      const StepReport& rep = est.last_report();
      if (rep.pseudo_variance > 0.0) {
        nis_sum += rep.pseudo_innovation * rep.pseudo_innovation / rep.pseudo_variance;
        nis_n += 1.0;
      }
      if (next < snapshots.size() && tr.t >= snapshots[next]) {
        nees_sum[next] += testing::nees_model(est, tr, c);
        ++next;
      }
    });
  }
  // THEN the run-averaged NEES at each snapshot lies in the 95 % band of chi2(27 N) / N
  int bad = -1;
  EXPECT_TRUE(testing::anees_within_band("filter", nees_sum, snapshots, kRuns, bad))
      << "first outside at t = " << (bad >= 0 ? snapshots[bad] : 0.0);
  // and the mean NIS of the pseudo-measurement lies in the 95 % band of chi2(n) / n
  EXPECT_TRUE(testing::mean_nis_within_band(nis_sum, nis_n));
}

}  // namespace
}  // namespace twinspin
