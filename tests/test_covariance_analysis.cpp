// The covariance analysis (tools/lib/covariance_analysis.h, twinspin-covariance): its
// recursion is the filter's (the dense oracle and the full filter step give the same P),
// what a still base and the paper's motion observe (MODEL.md §5, end), and the limiting
// sigma grows with the noise.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fusion/units.h"
#include "tests/support/dense_step.h"
#include "tests/support/tool_runner.h"
#include "tools/lib/covariance_analysis.h"
#include "tools/lib/state_units.h"

namespace twinspin {
namespace {

using namespace state;
using tools::CovarianceScenario;
using tools::StateSigma;
using tools::TrajectoryOptions;

// Largest |A - B| relative to the scale of each entry, sqrt(A_ii A_jj).
double relative_difference(const FilterMat& A, const FilterMat& B) {
  double worst = 0.0;
  for (int i = 0; i < kNF; ++i) {
    for (int j = 0; j < kNF; ++j) {
      const double scale = std::sqrt(A(i, i) * A(j, j));
      if (scale > 0.0) worst = std::max(worst, std::abs(A(i, j) - B(i, j)) / scale);
    }
  }
  return worst;
}

TrajectoryOptions short_paper_run() {
  TrajectoryOptions t;
  t.scenario = CovarianceScenario::kPaper;
  t.still_duration = 1.0;
  t.duration = 4.0;  // 3 s of the paper's motion: every row of the model excited
  return t;
}

const StateSigma& find(const std::vector<StateSigma>& v, int index) { return v[static_cast<std::size_t>(index)]; }

TEST(CovarianceAnalysis, RecursionIsTheFiltersCovarianceStep) {
  // GIVEN the noise-free inputs of a short paper run with Table 1 errors, and three
  // covariances from the same start: the analysis' recursion, the dense oracle of the
  // step linearised at the same true states, and the filter stepping on its own estimate.
  // The readings inside F are the raw ones (smoothing half window 0): then the filter at
  // the truth sees no residual and stays there (the smoothing fit of curved noise-free
  // readings moves its estimate 0.07 sigma in these 3 s of motion).
  const ErrorFilterOptions o;
  TrajectoryOptions t = short_paper_run();
  t.error_seed = 7;
  t.smoothing_half_window = 0.0;
  tools::TrueTrajectory traj(t);
  tools::CovarianceRecursion rec(o);
  rec.start(traj.x_start());
  FilterMat P_dense = rec.P0();
  FilterVec x_dense;
  ErrorFilter filter(o);
  filter.reset(traj.x_start(), rec.P0());
  tools::TrueStep st;
  std::size_t steps = 0;
  FilterVec x_now = traj.x_start();
  // WHEN all three step over the run
  while (traj.next(st)) {
    rec.step(st);
    testing::dense_step(st.x_prev, P_dense, st.in, o, x_dense, P_dense);
    filter.step(st.in);
    x_now = st.x_now;
    ++steps;
  }
  EXPECT_EQ(traj.lag(), 0u);
  EXPECT_EQ(steps, 399u);
  EXPECT_EQ(steps, traj.steps());
  // THEN the recursion's P is the oracle's to rounding
  const double vs_dense = relative_difference(rec.P(), P_dense);
  EXPECT_LT(vs_dense, 1e-9);
  // and the filter's own to first order in how far its estimate strayed from the truth
  // (noise-free readings keep it there up to the model's discretisation error; it is
  // linearised at the estimate, the analysis at the truth)
  double strayed = 0.0;
  for (int i = 0; i < kN; ++i)
    strayed = std::max(strayed, std::abs(filter.x()(i) - x_now(i)) / std::sqrt(filter.P()(i, i)));
  const double vs_filter = relative_difference(rec.P(), filter.P());
  std::printf(
      "relative difference of P: dense oracle %.2e, filter on its own estimate %.2e (estimate %.2e sigma "
      "from the truth)\n",
      vs_dense, vs_filter, strayed);
  EXPECT_LT(strayed, 1e-3);
  EXPECT_LT(vs_filter, 10.0 * strayed);
  // and the run taught it something (the comparison is not of two priors)
  EXPECT_GT(relative_difference(rec.P(), rec.P0()), 0.5);
}

// MODEL.md §5, end: on a still base only the biases, the rotation-axis scale errors and the
// misalignments against the rotation axis (alpha_x^z, alpha_z^x) converge.
const std::vector<int> kObservableStill = {kEpsA,
                                           kEpsA + 1,
                                           kEpsA + 2,
                                           kEpsB,
                                           kEpsB + 1,
                                           kEpsB + 2,
                                           c_index(kCA, 1, 1),
                                           c_index(kCB, 0, 0),
                                           c_index(kCA, 0, 1),
                                           c_index(kCA, 2, 1),
                                           c_index(kCB, 1, 0),
                                           c_index(kCB, 2, 0)};

TEST(CovarianceAnalysis, StillBaseKeepsUnobservableStatesAtTheirPrior) {
  // GIVEN a still base for 120 s with both tables turning, Table 1 noise, the thesis'
  // 27 states (with the real-rig states two biases go unseen: test below)
  TrajectoryOptions t;
  t.scenario = CovarianceScenario::kStill;
  t.duration = 120.0;
  ErrorFilterOptions o;
  o.rig_errors = false;
  const auto r = tools::propagate(t, {o});
  const std::vector<StateSigma> s = tools::state_sigmas(r[0]);
  ASSERT_EQ(s.size(), names().size());
  // THEN the observable states shrink well below their prior
  for (int i : kObservableStill) {
    EXPECT_LT(find(s, i).sigma, 0.3 * find(s, i).prior) << names()[static_cast<std::size_t>(i)];
    EXPECT_FALSE(find(s, i).unobservable(0.9));
  }
  // and every other error state of the thesis' model keeps (at least 90 % of) its prior
  for (int i = kErr; i < kNThesis; ++i) {
    if (std::find(kObservableStill.begin(), kObservableStill.end(), i) != kObservableStill.end()) continue;
    EXPECT_TRUE(find(s, i).unobservable(0.9))
        << names()[static_cast<std::size_t>(i)] << " sigma/prior " << find(s, i).sigma / find(s, i).prior;
  }
}

// MODEL.md §11 on a still, level base: gravity sweeps through the sensor frames the tables
// turn, so the columns of G that multiply f_x, f_z (IMU A, table about y_b) and f_y, f_z
// (IMU B, about x_b) are excited; the f_y column of A and the f_x column of B never are.
// The four excited diagonal entries share the direction of G_A = G_B = k E, which the
// gyro difference cannot see: each keeps at least half its prior (its component along
// the unit vector (1, 1, 1, 1) / 2).
const std::vector<int> kUnexcitedStill = {c_index(kGA, 0, 1), c_index(kGA, 1, 1), c_index(kGA, 2, 1),
                                          c_index(kGB, 0, 0), c_index(kGB, 1, 0), c_index(kGB, 2, 0)};
const std::vector<int> kExcitedDiagonalStill = {c_index(kGA, 0, 0), c_index(kGA, 2, 2), c_index(kGB, 1, 1),
                                                c_index(kGB, 2, 2)};
const std::vector<int> kExcitedOffDiagonalStill = {c_index(kGA, 1, 0), c_index(kGA, 2, 0), c_index(kGA, 0, 2),
                                                   c_index(kGA, 1, 2), c_index(kGB, 0, 1), c_index(kGB, 2, 1),
                                                   c_index(kGB, 0, 2), c_index(kGB, 1, 2)};

double ratio(const std::vector<StateSigma>& s, int i) { return find(s, i).sigma / find(s, i).prior; }

TEST(CovarianceAnalysis, StillBaseObservesTheGColumnsTheTablesTurnAndTau) {
  // GIVEN a still base for 60 s with both tables turning, the filter with its real-rig
  // states (the default), the estimator's readings (smoothed accelerometers, IMU B's rate
  // derivative), without and with the Earth-rate update
  TrajectoryOptions t;
  t.scenario = CovarianceScenario::kStill;
  t.duration = 60.0;
  const auto r = tools::propagate(t, {ErrorFilterOptions{}});
  const std::vector<StateSigma> s = tools::state_sigmas(r[0]);
  const auto r_earth = tools::propagate(t, {ErrorFilterOptions{}}, {.earth_rate = true});
  const std::vector<StateSigma> s_earth = tools::state_sigmas(r_earth[0]);
  // THEN the entries whose force column never moves keep their prior, either way
  for (int i : kUnexcitedStill) {
    EXPECT_GT(ratio(s, i), 0.999) << names()[static_cast<std::size_t>(i)];
    EXPECT_GT(ratio(s_earth, i), 0.999) << names()[static_cast<std::size_t>(i)];
  }
  // and the gyro difference alone learns the excited off-diagonal ones
  for (int i : kExcitedOffDiagonalStill) EXPECT_LT(ratio(s, i), 0.4) << names()[static_cast<std::size_t>(i)];
  // and the excited diagonal ones down to half their prior, no further (the common part)
  for (int i : kExcitedDiagonalStill) {
    EXPECT_LT(ratio(s, i), 0.55) << names()[static_cast<std::size_t>(i)];
    EXPECT_GT(ratio(s, i), 0.5 - 1e-6) << names()[static_cast<std::size_t>(i)];
    // which the Earth rate measures
    EXPECT_LT(ratio(s_earth, i), 0.05) << names()[static_cast<std::size_t>(i)];
  }
  // and the common part G_A = G_B = k E keeps its prior (sigma / sqrt(6)) exactly
  const StateSigma k = tools::common_g_sensitivity_sigma(r[0]);
  EXPECT_NEAR(k.prior, ErrorFilterOptions{}.sigma_g_sensitivity0 / std::sqrt(6.0), 1e-12);
  EXPECT_GT(k.sigma / k.prior, 0.9999);
  // and the biases along the rotation axes are unseen: eps_A_y looks like the part of G_B
  // that rotates f about x_b (a constant body-y rate on a level base), eps_B_x like G_A's
  // about y_b; the Earth rate tells them apart
  for (int i : {kEpsA + 1, kEpsB}) {
    EXPECT_GT(ratio(s, i), 0.95) << names()[static_cast<std::size_t>(i)];
    EXPECT_LT(ratio(s_earth, i), 0.5) << names()[static_cast<std::size_t>(i)];
  }
  // and tau is learnt from the tables' acceleration
  EXPECT_LT(ratio(s, kTau), 0.5);
}

TEST(CovarianceAnalysis, TauNeedsTheRateDerivativeOfTheSmoothedReadings) {
  // GIVEN 20 s still, the filter's readings raw (smoothing half window 0: no derivative of
  // IMU B's rate, as the estimator gives them then) or smoothed
  TrajectoryOptions t;
  t.scenario = CovarianceScenario::kStill;
  t.duration = 20.0;
  t.smoothing_half_window = 0.0;
  const auto raw = tools::state_sigmas(tools::propagate(t, {ErrorFilterOptions{}})[0]);
  t.smoothing_half_window = 0.25;
  const auto smoothed = tools::state_sigmas(tools::propagate(t, {ErrorFilterOptions{}})[0]);
  // THEN tau is unseen without it and learnt with it
  EXPECT_GT(ratio(raw, kTau), 0.9999);
  EXPECT_LT(ratio(smoothed, kTau), 0.7);
}

TEST(CovarianceAnalysis, EarthRateUpdateWhileStillMeasuresTheCommonPartOfG) {
  // GIVEN 10 s still then 50 s of the paper's motion, with and without the estimator's
  // Earth-rate update while still
  TrajectoryOptions t;
  t.still_duration = 10.0;
  t.duration = 60.0;
  const auto off = tools::propagate(t, {ErrorFilterOptions{}});
  const auto on = tools::propagate(t, {ErrorFilterOptions{}}, {.earth_rate = true});
  const StateSigma k_off = tools::common_g_sensitivity_sigma(off[0]);
  const StateSigma k_on = tools::common_g_sensitivity_sigma(on[0]);
  // THEN the motion excites every entry of G, the columns unseen on a still base too
  const auto s = tools::state_sigmas(off[0]);
  for (int i = kGA; i < kGB + 9; ++i) EXPECT_LT(ratio(s, i), 0.9) << names()[static_cast<std::size_t>(i)];
  // but without an absolute rate the common part keeps its prior at any motion
  EXPECT_GT(k_off.sigma / k_off.prior, 0.9999);
  // and 10 s of Earth-rate updates measure it
  EXPECT_LT(k_on.sigma / k_on.prior, 0.3);
}

TEST(CovarianceAnalysis, PaperMotionObservesEveryState) {
  // GIVEN 10 s still, then 50 s of the paper's body motion (MODEL.md §10)
  TrajectoryOptions t;
  t.still_duration = 10.0;
  t.duration = 60.0;
  // and the thesis' 27 states (the real-rig states switched off: zero prior, inactive; with
  // them the common part of G stays at its prior, test above)
  ErrorFilterOptions o;
  o.rig_errors = false;
  const auto r = tools::propagate(t, {o});
  // THEN every active state's sigma is below half its prior
  for (const StateSigma& x : tools::state_sigmas(r[0])) {
    if (x.active()) {
      EXPECT_LT(x.sigma, 0.5 * x.prior) << x.name;
    }
  }
}

TEST(CovarianceAnalysis, LimitingBiasSigmaGrowsWithEitherNoise) {
  // GIVEN a still base for 60 s and four filters: gyro 0.02 / 0.04 deg/s x encoder 0.01 / 0.1 deg
  TrajectoryOptions t;
  t.scenario = CovarianceScenario::kStill;
  t.duration = 60.0;
  const std::vector<tools::NoisePoint> points = {
      {0.02 * kDeg, 0.01 * kDeg}, {0.04 * kDeg, 0.01 * kDeg}, {0.02 * kDeg, 0.1 * kDeg}, {0.04 * kDeg, 0.1 * kDeg}};
  std::vector<ErrorFilterOptions> filters;
  filters.reserve(points.size());
  for (const auto& p : points) filters.push_back(tools::with_noise(ErrorFilterOptions{}, p));
  const auto r = tools::propagate(t, filters);
  // THEN more gyro noise or more encoder noise gives a larger sigma of every bias
  for (int i : {kEpsA, kEpsA + 1, kEpsA + 2, kEpsB, kEpsB + 1, kEpsB + 2}) {
    auto sigma = [&](std::size_t k) { return std::sqrt(r[k].P(i, i)); };
    const auto name = names()[static_cast<std::size_t>(i)];
    EXPECT_GT(sigma(1), sigma(0)) << name << ": gyro noise, fine encoder";
    EXPECT_GT(sigma(3), sigma(2)) << name << ": gyro noise, coarse encoder";
    EXPECT_GT(sigma(2), sigma(0)) << name << ": encoder noise, quiet gyro";
    EXPECT_GT(sigma(3), sigma(1)) << name << ": encoder noise, noisy gyro";
  }
}

TEST(CovarianceAnalysis, AStateSwitchedOffStaysOffAndIsNotCalledUnobservable) {
  // GIVEN a filter with every state of the layout on (the real-rig states too) whose delta
  // has no prior (known exactly: switched off)
  ErrorFilterOptions o;
  o.rig_errors = true;
  o.sigma_delta0 = 0.0;
  TrajectoryOptions t = short_paper_run();
  const auto r = tools::propagate(t, {o});
  // THEN delta keeps a zero variance and counts as inactive; the others are active
  for (const StateSigma& x : tools::state_sigmas(r[0])) {
    if (x.name == "delta") {
      EXPECT_FALSE(x.active());
      EXPECT_EQ(x.sigma, 0.0);
    } else {
      EXPECT_TRUE(x.active()) << x.name;
    }
  }
}

TEST(CovarianceAnalysis, DisplayUnitsFollowTheStateNames) {
  EXPECT_EQ(tools::display_unit("eps_a_z").label, "deg/h");
  EXPECT_DOUBLE_EQ(tools::display_unit("eps_a_z").si_per_unit, kDph);
  EXPECT_EQ(tools::display_unit("ca_22").label, "ppm");
  EXPECT_EQ(tools::display_unit("cb_12").label, "arcmin");
  EXPECT_EQ(tools::display_unit("delta").label, "arcmin");
  EXPECT_EQ(tools::display_unit("gs_a_13").label, "deg/s/g");
  EXPECT_EQ(tools::display_unit("tau_b").label, "ms");
  EXPECT_EQ(tools::display_unit("something_new").label, "SI");
}

class CovarianceTool : public testing::ToolTest {};

TEST_F(CovarianceTool, JsonHasEveryStateAtEveryGridPointAndBadArgumentsExit2) {
  // GIVEN a 2 x 2 grid over a short still run
  std::string out, err;
  ASSERT_EQ(
      run("twinspin-covariance",
          "--scenario still --duration-s 20 --gyro-sigma-dps 0.02,0.04 --encoder-sigma-deg 0.01,0.1 --json", out, err),
      0)
      << err;
  // THEN every state is listed with a verdict, and each grid point holds every state
  for (const auto name : names()) {
    EXPECT_NE(out.find("{\"name\": \"" + std::string(name) + "\", \"unit\""), std::string::npos) << name;
  }
  std::size_t points = 0;
  for (std::size_t p = out.find("\"gyro_sigma_dps\""); p != std::string::npos;
       p = out.find("\"gyro_sigma_dps\"", p + 1))
    ++points;
  EXPECT_EQ(points, 5u);  // the grid and the reference point
  EXPECT_EQ(testing::json_text(out, "scenario"), "still");
  // and the common part of G follows them, unseen by the gyro difference
  EXPECT_NE(out.find("\"name\": \"gs_common\", \"unit\": \"deg/s/g\", \"prior\": 0.02041, \"verdict\": "
                     "\"unobservable\""),
            std::string::npos);
  EXPECT_NE(out.find("\"name\": \"delta\", \"unit\": \"arcmin\", \"prior\": 60, \"verdict\": \"unobservable\""),
            std::string::npos);
  EXPECT_NE(out.find("\"name\": \"eps_a_z\", \"unit\": \"deg/h\", \"prior\": 36, \"verdict\": \"observable\""),
            std::string::npos);
  // and bad arguments are refused with exit code 2, naming the option
  for (const std::string bad : {"--gyro-sigma-dps -0.01", "--grid-of nonsense", "--rate-hz 10", "--scenario spinning",
                                "--unobservable-ratio 2", "--earth-rate maybe", "--smoothing-s -1"}) {
    EXPECT_EQ(run("twinspin-covariance", bad, out, err), 2) << bad << ": " << err;
    EXPECT_NE(err.find(bad.substr(0, bad.find(' '))), std::string::npos) << err;
  }
}

}  // namespace
}  // namespace twinspin
