// The real-rig states of MODEL.md §11 (gyro g-sensitivity G_A, G_B, IMU B's time offset
// tau) on the simulator against truth: on a still base the columns of G that gravity never
// reaches stay at their prior; on a realistic rig (the paper's motion with the §11 errors)
// tau and the excited entries of G are recovered within 3 sigma; Monte Carlo NEES and NIS
// of the 46 model states inside the 95 % chi-square bands; the switch to the thesis' 27
// states reproduces that filter.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "fusion/twin_estimator.h"
#include "sensors/sim/rig_simulator.h"
#include "sensors/truth_state.h"
#include "tests/support/consistency.h"

namespace twinspin {
namespace {

using namespace state;
using testing::run;

struct End {
  StateVec x, x_true;
  StateMat P, P0;
};

End run_to_end(const sim::SimOptions& so, const EstimatorOptions& eo) {
  End r;
  r.P0 = ErrorFilter(eo.filter).initial_covariance().topLeftCorner<kN, kN>();
  run(so, eo, [&](const TwinEstimator& est, const TruthRow& tr, const TruthConstants& c) {
    r.x = est.bank().model_state();
    r.P = est.bank().covariance().topLeftCorner<kN, kN>();
    r.x_true = true_state(tr, c);
  });
  return r;
}

// The real-rig errors of the realistic rig (twinspin-sim --rig realistic: G sigma 0.05
// deg/s/g per entry, tau_b 2 ms, table ripple).
sim::SimOptions realistic(std::uint64_t seed, double duration) {
  sim::SimOptions so;
  so.seed = seed;
  so.duration = duration;
  sim::apply_rig_preset(so, sim::RigPreset::kRealistic);
  return so;
}

// The estimator as configured by default: the real-rig states with the tilt and Earth-rate
// updates (the latter reaches combinations of G on a still base, earth_rate_update.h).
EstimatorOptions with_rig_errors() {
  EstimatorOptions eo;
  eo.filter.rig_errors = true;
  return eo;
}

// Column j (0-based) of G_A or G_B: its three entries.
std::vector<int> g_column(int base, int j) { return {c_index(base, 0, j), c_index(base, 1, j), c_index(base, 2, j)}; }

TEST(FilterRigErrors, StillBaseUnexcitedColumnsStayAtPrior) {
  // GIVEN a level vehicle at rest for 600 s with both tables turning and the realistic rig's
  // errors: gravity sweeps through x, z of IMU A's platform (it turns about y_b) and y, z of
  // IMU B's (about x_b), never through A's y or B's x (MODEL.md §11)
  sim::SimOptions so = realistic(5, 600.0);
  so.profile.kind = sim::ProfileKind::kStill;
  const End r = run_to_end(so, with_rig_errors());
  // THEN the columns of G multiplying A's f_y and B's f_x keep their prior: sigma not
  // shrunk, the estimate near zero: within what the information gained allows plus a fifth
  // of the prior sigma, the allowance of the unobservable states of MODEL.md §5
  // (test_filter_consistency.cpp; here up to 0.6 sigma0 was measured, seed 5: the
  // accelerometers' residual biases excite these columns a little, ~0.01 m/s^2)
  std::vector<int> unexcited = g_column(kGA, 1);
  for (int i : g_column(kGB, 0)) unexcited.push_back(i);
  for (int i : unexcited) {
    const double sigma0 = std::sqrt(r.P0(i, i)), sigma = std::sqrt(r.P(i, i));
    std::printf("%s: estimate %.3f sigma0, true %.3f sigma0, sigma %.3f sigma0\n", names()[i].data(), r.x(i) / sigma0,
                r.x_true(i) / sigma0, sigma / sigma0);
    EXPECT_GT(sigma, 0.95 * sigma0) << names()[i];
    EXPECT_LT(std::abs(r.x(i)), 3.0 * std::sqrt(sigma0 * sigma0 - sigma * sigma) + 0.2 * sigma0) << names()[i];
    EXPECT_LT(std::abs(r.x(i) - r.x_true(i)), 3.0 * sigma) << names()[i];
  }
  // and tau, which the tables' acceleration excites, is found within 3 sigma, sigma well
  // below its 5 ms prior (0.7 ms after 600 s still, seed 5; the motion brings it to
  // 0.05 ms, next test)
  const double s_tau = std::sqrt(r.P(kTau, kTau));
  std::printf("tau: %.4f ms, true %.4f ms, sigma %.4f ms\n", r.x(kTau) * 1e3, r.x_true(kTau) * 1e3, s_tau * 1e3);
  EXPECT_LT(s_tau, 0.2 * std::sqrt(r.P0(kTau, kTau)));
  EXPECT_LT(std::abs(r.x(kTau) - r.x_true(kTau)), 3.0 * s_tau);
}

TEST(FilterRigErrors, RealisticRigRecoversTauAndExcitedG) {
  // GIVEN the realistic rig: 600 s still, then 600 s of the paper's motion
  const sim::SimOptions so = realistic(7, 1200.0);
  const End r = run_to_end(so, with_rig_errors());
  // THEN tau is found within 3 sigma (sigma far below the prior)
  const double s_tau = std::sqrt(r.P(kTau, kTau));
  std::printf("tau: %.4f ms, true %.4f ms, sigma %.4f ms\n", r.x(kTau) * 1e3, r.x_true(kTau) * 1e3, s_tau * 1e3);
  EXPECT_LT(s_tau, 0.05 * std::sqrt(r.P0(kTau, kTau)));
  EXPECT_LT(std::abs(r.x(kTau) - r.x_true(kTau)), 3.0 * s_tau);
  // and every entry of G the motion excites (sigma below half its prior) lies within 3
  // sigma of the truth; most entries are excited
  int excited = 0;
  for (int i = kGA; i < kTau; ++i) {
    const double sigma0 = std::sqrt(r.P0(i, i)), sigma = std::sqrt(r.P(i, i));
    const double err = r.x(i) - r.x_true(i);
    std::printf("%s: true %+.3f, error %+.3f, sigma %.3f (prior sigma units)\n", names()[i].data(),
                r.x_true(i) / sigma0, err / sigma0, sigma / sigma0);
    if (sigma > 0.5 * sigma0) continue;
    ++excited;
    EXPECT_LT(std::abs(err), 3.0 * sigma) << names()[i];
  }
  EXPECT_GE(excited, 12);
}

TEST(FilterRigErrors, MonteCarloNeesAndNisWithinChiSquareBounds) {
  // GIVEN 12 seeded runs of 60 s still + 240 s of the paper's motion with G drawn from the
  // filter's prior (0.05 deg/s/g per entry) and tau drawn from N(0, 2 ms) (the filter's
  // prior sigma set to 2 ms to match), without the table ripple the filter does not model
  constexpr int kRuns = 12;
  const std::vector<double> snapshots = {50.0, 150.0, 299.0};
  std::vector<double> nees_sum(snapshots.size(), 0.0);
  double nis_sum = 0.0, nis_n = 0.0;
  std::mt19937_64 rng(41);
  std::normal_distribution<double> tau(0.0, 2e-3);
  for (int run_i = 0; run_i < kRuns; ++run_i) {
    sim::SimOptions so = realistic(300 + static_cast<std::uint64_t>(run_i), 300.0);
    so.profile.still_duration = 60.0;
    so.table_ripple_amplitude = 0.0;
    so.time_offset_b = tau(rng);
    EstimatorOptions eo = with_rig_errors();
    eo.filter.sigma_time_offset0 = 2e-3;
    std::size_t next = 0;
    run(so, eo, [&](const TwinEstimator& est, const TruthRow& tr, const TruthConstants& c) {
      const StepReport& rep = est.last_report();
      // (The simulated body rate steps from 0 to 6.7 deg/s where the motion starts; IMU B's
      // mean over its shifted interval across a step is not the first-order tau dJ_B/dt of
      // the model (NIS ~800 for that sample, enough to move the mean by 0.03). A vehicle's
      // rate does not step; the second around it is left out of the NIS.)
      const bool rate_step = std::abs(tr.t - so.profile.still_duration) < 0.5;
      if (rep.pseudo_variance > 0.0 && !rate_step) {
        nis_sum += rep.pseudo_innovation * rep.pseudo_innovation / rep.pseudo_variance;
        nis_n += 1.0;
      }
      if (next < snapshots.size() && tr.t >= snapshots[next]) {
        nees_sum[next] += testing::nees_model(est, tr, c);
        ++next;
      }
    });
  }
  // THEN the run-averaged NEES of the 46 states lies in the 95 % band of chi2(46 N) / N
  int bad = -1;
  EXPECT_TRUE(testing::anees_within_band("rig errors", nees_sum, snapshots, kRuns, bad, kN))
      << "first outside at t = " << (bad >= 0 ? snapshots[bad] : 0.0);
  // and the mean NIS of the pseudo-measurement in the 95 % band of chi2(n) / n
  EXPECT_TRUE(testing::mean_nis_within_band(nis_sum, nis_n));
}

// The isotropic g-sensitivity k E in both IMUs (MODEL.md §11, end): the gyro difference
// cannot see it; k g is a vertical rate error (0.01 deg/s/g: 36 deg of heading in 1 h).
struct IsotropicRun {
  double k = 0.0, k_true = 0.0, sigma_k = 0.0, sigma_k0 = 0.0;  // rad/s per m/s^2
  double max_heading_error = 0.0;                               // rad, over the run
};

IsotropicRun isotropic_run(bool earth_rate) {
  // 120 s still (tables turning), then 180 s of the paper's motion; Table 1 errors and
  // G_A = G_B = 0.01 deg/s/g E, nothing else of §11.
  sim::SimOptions so;
  so.seed = 11;
  so.duration = 300.0;
  so.profile.still_duration = 120.0;
  const Mat3 G = 0.01 * kDpsPerG * Mat3::Identity();
  so.gyro_g_sensitivity_a = G;
  so.gyro_g_sensitivity_b = G;
  EstimatorOptions eo = with_rig_errors();
  eo.earth_rate.enabled = earth_rate;
  // k^: the mean of the diagonal entries gravity reaches on a level vehicle (A's x, z and
  // B's y, z columns; A's f_y and B's f_x stay near zero), each k for k E.
  StateVec w = StateVec::Zero();
  for (int i : {c_index(kGA, 0, 0), c_index(kGA, 2, 2), c_index(kGB, 1, 1), c_index(kGB, 2, 2)}) w(i) = 0.25;
  IsotropicRun r;
  r.sigma_k0 = std::sqrt(w.dot(ErrorFilter(eo.filter).initial_covariance().topLeftCorner<kN, kN>() * w));
  sim::RigSimulator rig(so);
  TwinEstimator est(eo);
  std::vector<TruthRow> truth;
  SyncedSample s;
  TruthRow t;
  Estimate e;
  while (rig.next(s, t)) {
    truth.push_back(t);
    if (est.process(s, e) && e.mode != Mode::kAlignment)
      r.max_heading_error = std::max(r.max_heading_error, std::abs(wrap_pi(e.euler.heading - t.euler.heading)));
  }
  r.k = w.dot(est.bank().model_state());
  r.k_true = w.dot(true_state(truth[truth.size() - 1 - est.lag()], rig.constants()));
  r.sigma_k = std::sqrt(w.dot(est.bank().covariance().topLeftCorner<kN, kN>() * w));
  std::printf("earth rate %s: k^ %.5f, true %.5f, sigma %.5f (prior %.5f) deg/s/g; largest heading error %.3f deg\n",
              earth_rate ? "on " : "off", r.k / kDpsPerG, r.k_true / kDpsPerG, r.sigma_k / kDpsPerG,
              r.sigma_k0 / kDpsPerG, r.max_heading_error / kDeg);
  return r;
}

TEST(FilterRigErrors, IsotropicGSensitivityFoundOnlyByTheEarthRateUpdate) {
  // GIVEN the isotropic case of MODEL.md §11 (k = 0.01 deg/s/g in both IMUs)
  const IsotropicRun with = isotropic_run(true), without = isotropic_run(false);
  // THEN with the Earth-rate update at the still start k is found: its sigma falls to a
  // tenth of the prior and the estimate is within 3 sigma of the truth, and the heading
  // stays within 0.3 deg over the run
  EXPECT_LT(with.sigma_k, 0.1 * with.sigma_k0);
  EXPECT_LT(std::abs(with.k - with.k_true), 3.0 * with.sigma_k);
  EXPECT_LT(with.max_heading_error, 0.3 * kDeg);
  // and without it k keeps most of its prior sigma (0.81 of it measured: the gyro difference
  // sees the differences of these entries, not their common part), stays unestimated, and
  // the heading drifts by k g t (0.01 deg/s over the 290 s since the levelling: 2.9 deg)
  EXPECT_GT(without.sigma_k, 0.75 * without.sigma_k0);
  EXPECT_GT(std::abs(without.k - without.k_true), 0.5 * std::abs(without.k_true));
  EXPECT_GT(without.max_heading_error, 2.0 * kDeg);
}

TEST(FilterRigErrors, SwitchedOffReproducesTheThesisFilter) {
  // GIVEN the paper scenario (seed 3, 60 s still, 60 s of motion) and the filter with
  // filter.rig_errors off
  sim::SimOptions so;
  so.seed = 3;
  so.duration = 120.0;
  so.profile.still_duration = 60.0;
  EstimatorOptions eo;
  eo.filter.rig_errors = false;
  eo.gravity.enabled = false;  // the thesis' filter: no tilt or Earth-rate updates either
  eo.earth_rate.enabled = false;
  sim::RigSimulator rig(so);
  TwinEstimator est(eo);
  SyncedSample s;
  TruthRow t;
  Estimate e;
  while (rig.next(s, t)) est.process(s, e);
  // THEN the attitude, the 27 states and their sigmas are those of the 27-state filter
  // before the real-rig states existed (printed by it for this run; they differ from it in
  // the last digits only, where the sums of the longer state vector round differently)
  const double euler[3] = {0.25441566682572198, -0.17552853050691555, 0.0023386575072588101};
  const double sigma_euler[3] = {0.017465630681917373, 0.0014107260419118865, 0.0011026113424697783};
  const double x[kNThesis] = {
      -0.00012266175779862814, 0.00017428240208991388, 0.00013597554436668941, -0.0035113981570359036,
      0.031455334969877589,    0.0039833757868776238,  -0.0010187750649674038, 0.024726426337402064,
      0.016316978894672134,    0.00041165342601778523, 0.0021007921536462977,  0.00025666910597135371,
      -0.00033288008302047577, 0.00012704835945676705, 0.0018769606711926219,  0.011970726504949132,
      -0.019284448231067491,   -0.0221048588291201,    -0.0024689594457195855, 0.0083472461751751097,
      -0.0071787059396527008,  -0.0052649768364562664, -0.0031329083847150456, -0.00012185974697788527,
      -7.2924773358449716e-05, 8.9655609874923954e-05, 0.0048382415809838202,
  };
  const double sigma[kNThesis] = {
      8.1355349847263162e-05, 8.1953703273374289e-05, 0.00018446781018010972, 0.00019042014139910625,
      0.00016923679953338537, 6.6906854341586177e-05, 5.418114457047075e-05,  3.2321390190613778e-05,
      0.00016890836720699582, 0.00018051753505516493, 0.00017378717291247276, 4.4095866886469283e-05,
      3.7980493166632313e-05, 3.5421616256647707e-05, 5.308608228209856e-05,  6.6915728898749456e-05,
      3.1943614865649405e-05, 0.00018462449332539875, 0.00018686068485905964, 0.00015884444341977841,
      0.00017812579123471846, 0.00015895811041937379, 0.00017480700957972825, 3.8613493310738617e-05,
      4.3717961765066481e-05, 3.5683767473366255e-05, 0.00013430044287559835,
  };
  auto same = [](double got, double want) { return std::abs(got - want) <= 1e-9 * std::abs(want) + 1e-16; };
  EXPECT_TRUE(same(e.euler.heading, euler[0])) << e.euler.heading;
  EXPECT_TRUE(same(e.euler.pitch, euler[1])) << e.euler.pitch;
  EXPECT_TRUE(same(e.euler.roll, euler[2])) << e.euler.roll;
  EXPECT_TRUE(same(e.sigma_euler.heading, sigma_euler[0])) << e.sigma_euler.heading;
  EXPECT_TRUE(same(e.sigma_euler.pitch, sigma_euler[1])) << e.sigma_euler.pitch;
  EXPECT_TRUE(same(e.sigma_euler.roll, sigma_euler[2])) << e.sigma_euler.roll;
  for (int i = 0; i < kNThesis; ++i) {
    EXPECT_TRUE(same(e.x(i), x[i])) << names()[i] << " " << e.x(i) << " want " << x[i];
    EXPECT_TRUE(same(e.sigma(i), sigma[i])) << "sigma_" << names()[i] << " " << e.sigma(i) << " want " << sigma[i];
  }
  // and the real-rig states are zero with zero sigma
  for (int i = kGA; i < kN; ++i) {
    EXPECT_EQ(e.x(i), 0.0) << names()[i];
    EXPECT_EQ(e.sigma(i), 0.0) << names()[i];
  }
}

}  // namespace
}  // namespace twinspin
