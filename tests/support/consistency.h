// Monte Carlo consistency checks (NEES, NIS) of the estimator against the simulator's
// truth: chi-square bounds and the NEES of the model states (MODEL.md §5, §11).
#pragma once

#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Cholesky>

#include "fusion/twin_estimator.h"
#include "sensors/sim/rig_simulator.h"
#include "sensors/truth_state.h"

namespace twinspin::testing {

/// Runs the estimator over a simulation; calls visit(estimator, truth at the filter's
/// time, constants) after every filter step.
template <typename Visit>
void run(const sim::SimOptions& so, const EstimatorOptions& eo, Visit visit) {
  sim::RigSimulator rig(so);
  TwinEstimator est(eo);
  std::vector<TruthRow> truth;
  SyncedSample s;
  TruthRow t;
  Estimate e;
  while (rig.next(s, t)) {
    truth.push_back(t);
    est.process(s, e);
    if (est.stats().filter_steps > 0) visit(est, truth[truth.size() - 1 - est.lag()], rig.constants());
  }
}

/// Chi-square quantile by the Wilson–Hilferty approximation (accurate to < 0.5 % for k > 30);
/// z is the standard normal quantile (1.959964 for 97.5 %).
inline double chi2_quantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3);
}

/// The 95 % band of the mean of `runs` independent chi2(dof) values.
struct MeanChi2Band {
  double lo, hi;
};
inline MeanChi2Band mean_chi2_band(double dof, double runs) {
  return {chi2_quantile(dof * runs, -1.959964) / runs, chi2_quantile(dof * runs, 1.959964) / runs};
}

/// The model states a filter with these options estimates: the 27 of MODEL.md §5, and the
/// 19 of §11 after them unless rig_errors is off.
inline int model_dof(const ErrorFilterOptions& o) { return o.rig_errors ? state::kN : state::kNThesis; }

/// NEES of the estimator's model states (the bank's combined estimate and covariance;
/// model_dof of them) against the truth row at the filter's own time.
inline double nees_model(const TwinEstimator& est, const TruthRow& tc, const TruthConstants& c) {
  const int n = model_dof(est.bank().filter_options());
  const Eigen::VectorXd err = (est.bank().model_state() - true_state(tc, c)).head(n);
  const Eigen::MatrixXd P = est.bank().covariance().topLeftCorner(n, n);
  return err.dot(P.ldlt().solve(err));
}

/// Prints the run-averaged NEES at each snapshot time and returns whether every one lies in
/// the 95 % band of chi2(dof runs) / runs; `bad` gets the first snapshot outside (or -1).
inline bool anees_within_band(const char* label, const std::vector<double>& nees_sums, const std::vector<double>& times,
                              int runs, int& bad, int dof = state::kNThesis) {
  const MeanChi2Band band = mean_chi2_band(dof, runs);
  bad = -1;
  for (std::size_t j = 0; j < times.size(); ++j) {
    const double anees = nees_sums[j] / runs;
    std::printf("%s ANEES at t = %.0f s: %.2f (95 %% band %.2f .. %.2f)\n", label, times[j], anees, band.lo, band.hi);
    if (bad < 0 && !(anees > band.lo && anees < band.hi)) bad = static_cast<int>(j);
  }
  return bad < 0;
}

/// Prints the mean NIS of n scalar updates (sum nis_sum) and returns whether it lies in the
/// 95 % band of chi2(n) / n.
inline bool mean_nis_within_band(double nis_sum, double n) {
  const MeanChi2Band band = mean_chi2_band(1.0, n);
  const double mean_nis = nis_sum / n;
  std::printf("mean NIS %.5f over %.0f updates (95 %% band %.5f .. %.5f)\n", mean_nis, n, band.lo, band.hi);
  return mean_nis > band.lo && mean_nis < band.hi;
}

}  // namespace twinspin::testing
