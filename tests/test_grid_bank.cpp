// The adaptive grid bank (MODEL.md §7, grid_bank.h): the single EKF bit for bit at M = 1,
// weights normalised and finite under extreme innovations, the collapse reset, a theta on
// the grid attracting the weight, the two linearisations, and Monte Carlo NEES of the
// combined estimate.
#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include "fusion/grid_bank.h"
#include "fusion/twin_estimator.h"
#include "sensors/sim/rig_simulator.h"
#include "sensors/truth_state.h"
#include "tests/support/consistency.h"
#include "tests/support/simulated_inputs.h"

namespace twinspin {
namespace {

using namespace state;

using testing::simulated_inputs;

double weight_sum(const GridBank& b) {
  double s = 0.0;
  for (std::size_t j = 0; j < b.size(); ++j) s += b.weight(j);
  return s;
}

TEST(GridBank, SizeOneIsTheSingleFilterBitForBit) {
  // GIVEN one error filter and a bank of size 1 with the same options
  const std::vector<FilterInput> inputs = simulated_inputs(60.0, 5);
  ErrorFilterOptions fo;
  ErrorFilter single(fo);
  GridBank bank(fo, BankOptions{});
  single.reset(inputs[0].enc_a, inputs[0].enc_b);
  bank.reset(inputs[0].enc_a, inputs[0].enc_b);
  single.start_attitude(Mat3::Identity() * 1e-6);
  bank.start_attitude(Mat3::Identity() * 1e-6);
  // WHEN both run the same inputs, with the attitude error removed after every step and a
  // stretch of missing gyro rows
  for (std::size_t k = 1; k < inputs.size(); ++k) {
    FilterInput in = inputs[k];
    in.omega_used = single.body_rate(single.x()(kPhiA), single.x()(kPhiB), in.gyro) + Vec3(1e-4, -2e-4, 3e-4);
    in.gyro_valid = !(k > 3000 && k < 3100);
    const StepReport a = single.step(in);
    const BankReport b = bank.step(in);
    // THEN states, covariances and the likelihood agree exactly, every step
    ASSERT_EQ(single.x(), bank.x()) << "step " << k;
    ASSERT_EQ(single.P(), bank.covariance()) << "step " << k;
    ASSERT_EQ(a.log_likelihood, b.best.log_likelihood) << "step " << k;
    const Vec3 psi = single.x().segment<3>(kPsi);
    single.remove_attitude_error(psi);
    bank.remove_attitude_error(psi);
  }
  EXPECT_EQ(bank.status(), BankStatus::kSingle);
  EXPECT_EQ(bank.weight(0), 1.0);
  EXPECT_EQ(bank.theta_estimate().theta, fo.theta);
}

TEST(GridBank, APriorWithoutTheRealRigStatesLeavesThemAtTheFiltersOwnPrior) {
  // GIVEN a bank with the real-rig states (MODEL.md §11) and a learnt prior of the 27-state
  // filter: its G and tau block zero, as a file saved before them or with them off holds
  ErrorFilterOptions fo;
  fo.rig_errors = true;
  BankOptions bo;
  bo.size = 3;
  GridBank bank(fo, bo);
  bank.reset(0.1, 0.2);
  const FilterMat P0 = bank.filter(0).P();
  ErrorPrior prior;
  for (int i = kErr; i < kNThesis; ++i) {
    prior.x(i) = 1e-4 * (i + 1);
    prior.P(i, i) = 1e-8 * (i + 1);
  }
  prior.P(kEpsA, kCA) = prior.P(kCA, kEpsA) = 1e-9;
  // WHEN the bank starts from it
  bank.start_from(prior);
  // THEN every filter has the learnt states and covariance, and for G and tau its own
  // initial sigma (not zero: they are still estimated), uncorrelated with the rest
  for (std::size_t j = 0; j < bank.size(); ++j) {
    const ErrorFilter& f = bank.filter(j);
    EXPECT_EQ(f.x().segment<kNThesis - kErr>(kErr), prior.x.segment<kNThesis - kErr>(kErr));
    EXPECT_EQ(f.P()(kEpsA, kCA), 1e-9);
    EXPECT_EQ(f.x().segment<kNRig>(kGA), (Eigen::Matrix<double, kNRig, 1>::Zero()));
    EXPECT_EQ((f.P().block<kNRig, kNRig>(kGA, kGA)), (P0.block<kNRig, kNRig>(kGA, kGA)));
    EXPECT_GT(f.P()(kGA, kGA), 0.0);
    EXPECT_EQ((f.P().block<kNRig, kNThesis>(kGA, 0).cwiseAbs().maxCoeff()), 0.0);
  }
  // AND a prior that has them is taken as it is
  prior.x(kTau) = 2e-3;
  prior.P(kTau, kTau) = 1e-8;
  bank.start_from(prior);
  EXPECT_EQ(bank.filter(1).x()(kTau), 2e-3);
  EXPECT_EQ(bank.filter(1).P()(kTau, kTau), 1e-8);
  EXPECT_EQ(bank.filter(1).P()(kGA, kGA), 0.0);
}

TEST(GridBank, GridIsUniformOrGeometricOverTheBounds) {
  BankOptions o;
  o.size = 4;
  o.theta_min = 0.0;
  o.theta_max = 3e-3;
  EXPECT_EQ(theta_grid(o, 1.0), (std::vector<double>{0.0, 1e-3, 2e-3, 3e-3}));
  o.spacing = GridSpacing::kGeometric;
  o.theta_min = 1e-4;
  o.theta_max = 1e-1;
  const std::vector<double> g = theta_grid(o, 1.0);
  for (std::size_t j = 0; j < g.size(); ++j) EXPECT_NEAR(g[j], 1e-4 * std::pow(10.0, static_cast<double>(j)), 1e-15);
  o.theta_min = 0.0;  // a geometric grid cannot start at 0
  EXPECT_THROW(theta_grid(o, 1.0), std::invalid_argument);
  o = BankOptions{};
  o.size = kMaxBankSize + 1;
  EXPECT_THROW(theta_grid(o, 1.0), std::invalid_argument);
}

TEST(GridBank, WeightsStayNormalisedAndFiniteUnderExtremeInnovationsAndCollapseResets) {
  // GIVEN a bank of 8 that has run 20 s of normal data
  const std::vector<FilterInput> inputs = simulated_inputs(40.0, 6);
  BankOptions bo;
  bo.size = 8;
  bo.collapse_time = 0.5;
  // (the thesis' 27 states: simulated_inputs gives raw readings inside F and no smoothed
  // specific force or dJ_B/dt, which the real-rig rows need)
  ErrorFilterOptions fo;
  fo.rig_errors = false;
  GridBank bank(fo, bo);
  bank.reset(inputs[0].enc_a, inputs[0].enc_b);
  std::size_t k = 1;
  for (; k < 2000; ++k) bank.step(inputs[k]);
  ASSERT_EQ(bank.resets(), 0u);
  ASSERT_EQ(bank.outlier_steps(), 0u);
  // WHEN IMU A's gyro saturates (+-250 deg/s, a fault the flags do not show) for 1 s
  bool saw_reset = false;
  std::size_t outliers = 0;
  for (std::size_t i = 0; i < 100; ++i, ++k) {
    FilterInput in = inputs[k];
    const double full_scale = 250.0 * kDeg;
    in.gyro.gyro_a = in.gyro.gyro_a_f = Vec3(full_scale, i % 2 == 0 ? -full_scale : full_scale, full_scale);
    const BankReport rep = bank.step(in);
    outliers += rep.outlier ? 1 : 0;
    saw_reset = saw_reset || rep.status == BankStatus::kReset;
    // THEN the weights stay finite, in [0, 1] and normalised, every step
    ASSERT_NEAR(weight_sum(bank), 1.0, 1e-12) << "step " << k;
    for (std::size_t j = 0; j < bank.size(); ++j) {
      ASSERT_TRUE(std::isfinite(bank.weight(j)) && bank.weight(j) >= 0.0 && bank.weight(j) <= 1.0) << j;
      ASSERT_TRUE(std::isfinite(bank.log_posterior(j))) << j;
    }
    ASSERT_TRUE(std::isfinite(bank.theta_estimate().theta));
  }
  // and the outliers did not move the weights; after collapse_time of them the bank reset
  EXPECT_GT(outliers, 40u);
  EXPECT_TRUE(saw_reset);
  EXPECT_GE(bank.resets(), 1u);
  // and when the data are sane again the weights move again and stay normalised
  const double w0 = bank.weight(0);
  for (std::size_t i = 0; i < 1000; ++i, ++k) bank.step(inputs[k]);
  EXPECT_NE(bank.weight(0), w0);
  EXPECT_NEAR(weight_sum(bank), 1.0, 1e-12);
  EXPECT_TRUE(bank.x().allFinite());
}

struct BankRun {
  std::vector<double> weights;
  ThetaPosterior theta;
  BankStatus status = BankStatus::kSingle;
};

BankRun run_bank(sim::ProfileKind profile, double duration, double theta_true, const BankOptions& bo) {
  sim::SimOptions so;
  so.seed = 11;
  so.duration = duration;
  so.profile.kind = profile;
  so.profile.still_duration = profile == sim::ProfileKind::kStill ? duration : 300.0;
  so.theta = theta_true;
  sim::RigSimulator rig(so);
  EstimatorOptions eo;
  eo.bank = bo;
  TwinEstimator est(eo);
  SyncedSample s;
  TruthRow t;
  Estimate e;
  while (rig.next(s, t)) est.process(s, e);
  BankRun r;
  for (std::size_t j = 0; j < est.bank().size(); ++j) r.weights.push_back(est.bank().weight(j));
  r.theta = est.bank().theta_estimate();
  r.status = est.bank().status();
  return r;
}

class ThetaOnTheGrid : public ::testing::TestWithParam<sim::ProfileKind> {};

TEST_P(ThetaOnTheGrid, AttractsTheWeight) {
  // GIVEN a grid of 5 over [0, 2.4e-3] deg/s^2/sqrt(Hz) and the true theta on its second
  // point, 6e-4
  BankOptions bo;
  bo.size = 5;
  bo.theta_max = 2.4e-3 * kDeg;
  const double theta_true = 6e-4 * kDeg;
  // WHEN the bank runs 20 min, still or moving (5 min still, then the paper's motion)
  const BankRun r = run_bank(GetParam(), 1200.0, theta_true, bo);
  // THEN that point carries the weight, the bank says it is locked and theta^ is within
  // 3 sigma of the truth
  EXPECT_GT(r.weights[1], 0.9) << r.weights[0] << " " << r.weights[1] << " " << r.weights[2];
  EXPECT_EQ(r.status, BankStatus::kLocked);
  EXPECT_LT(std::abs(r.theta.theta - theta_true), 3.0 * r.theta.sigma_theta)
      << r.theta.theta / kDeg << " +- " << r.theta.sigma_theta / kDeg;
  EXPECT_LT(r.theta.sigma_theta, 0.2 * theta_true);
}

INSTANTIATE_TEST_SUITE_P(StillAndMoving, ThetaOnTheGrid,
                         ::testing::Values(sim::ProfileKind::kStill, sim::ProfileKind::kPaper),
                         [](const auto& p) { return std::string(sim::to_string(p.param)); });

TEST(GridBank, ThetaBetweenGridPointsIsInterpolated) {
  // GIVEN a grid of 6 over [0, 3e-3] deg/s^2/sqrt(Hz) (points 6e-4 and 1.2e-3 around the
  // truth) and theta_true = 8.5e-4, 29 % from the nearest point in log theta
  BankOptions bo;
  bo.size = 6;
  const double theta_true = 8.5e-4 * kDeg;
  // WHEN the bank runs 20 min (5 min still, then the paper's motion)
  const BankRun r = run_bank(sim::ProfileKind::kPaper, 1200.0, theta_true, bo);
  // THEN theta^ is interpolated between the points, within 3 sigma and 10 % of the truth
  EXPECT_TRUE(r.theta.interpolated);
  EXPECT_LT(std::abs(r.theta.theta - theta_true), 3.0 * r.theta.sigma_theta)
      << r.theta.theta / kDeg << " +- " << r.theta.sigma_theta / kDeg;
  EXPECT_LT(std::abs(r.theta.theta - theta_true), 0.1 * theta_true) << r.theta.theta / kDeg;
}

TEST(GridBank, CombinedAndOwnLinearisationAgree) {
  // GIVEN the same inputs through a bank linearised once at the combined estimate and a
  // bank whose filters linearise at their own estimates
  const std::vector<FilterInput> inputs = simulated_inputs(120.0, 7);
  BankOptions bo;
  bo.size = 4;
  GridBank combined(ErrorFilterOptions{}, bo);
  bo.linearisation = BankLinearisation::kOwn;
  GridBank own(ErrorFilterOptions{}, bo);
  combined.reset(inputs[0].enc_a, inputs[0].enc_b);
  own.reset(inputs[0].enc_a, inputs[0].enc_b);
  for (std::size_t k = 1; k < inputs.size(); ++k) {
    combined.step(inputs[k]);
    own.step(inputs[k]);
  }
  // THEN the combined estimates differ by a small fraction of their sigma (the first-order
  // shift of the means is what separates them)
  // (the states of the options' model: without the MODEL.md §11 states the 27 of §5)
  for (int i = 0; i < testing::model_dof(own.filter_options()); ++i) {
    const double sigma = std::sqrt(own.variance()(i));
    EXPECT_LT(std::abs(combined.x()(i) - own.x()(i)), 0.05 * sigma) << names()[i];
  }
  for (std::size_t j = 0; j < combined.size(); ++j) EXPECT_NEAR(combined.weight(j), own.weight(j), 0.02) << j;
}

TEST(GridBank, MonteCarloNeesOfTheCombinedEstimateWithinChiSquareBounds) {
  // GIVEN 20 seeded runs of 60 s still + 240 s of the paper's motion with theta_true drawn
  // from the bank's prior, a grid of 4 over [3e-4, 1.2e-3] deg/s^2/sqrt(Hz) (the combined
  // estimate is the posterior mean under that prior, so it is consistent over it; a truth
  // off the grid makes the nearest filters over- or under-confident, see the benchmark)
  constexpr int kRuns = 20;
  BankOptions bo;
  bo.size = 4;
  bo.theta_min = 3e-4 * kDeg;
  bo.theta_max = 1.2e-3 * kDeg;
  const std::vector<double> grid = theta_grid(bo, 0.0);
  const std::vector<double> snapshots = {50.0, 100.0, 200.0, 299.0};
  std::vector<double> nees_sum(snapshots.size(), 0.0);
  for (int run_i = 0; run_i < kRuns; ++run_i) {
    sim::SimOptions so;
    so.seed = 200 + static_cast<std::uint64_t>(run_i);
    so.duration = 300.0;
    so.profile.still_duration = 60.0;
    so.theta = grid[static_cast<std::size_t>(run_i) % grid.size()];
    sim::RigSimulator rig(so);
    EstimatorOptions eo;
    eo.bank = bo;
    eo.filter.rig_errors = false;  // the thesis' 27 states on its model
    TwinEstimator est(eo);
    std::vector<TruthRow> truth;
    SyncedSample s;
    TruthRow t;
    Estimate e;
    std::size_t next = 0;
    while (rig.next(s, t)) {
      truth.push_back(t);
      est.process(s, e);
      if (est.stats().filter_steps == 0) continue;
      const TruthRow& tr = truth[truth.size() - 1 - est.lag()];
      if (next < snapshots.size() && tr.t >= snapshots[next]) {
        // WHEN the combined estimate with the spread term is compared with the truth
        nees_sum[next] += testing::nees_model(est, tr, rig.constants());
        ++next;
      }
    }
  }
  // THEN the run-averaged NEES at each snapshot lies in the 95 % band of chi2(27 N) / N
  int bad = -1;
  EXPECT_TRUE(testing::anees_within_band("bank", nees_sum, snapshots, kRuns, bad))
      << "first outside at t = " << (bad >= 0 ? snapshots[bad] : 0.0);
}

}  // namespace
}  // namespace twinspin
