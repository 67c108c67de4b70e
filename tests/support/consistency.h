// Monte Carlo consistency checks (NEES, NIS) of the estimator against the simulator's
// truth: chi-square bounds and the NEES of the 27 states of MODEL.md §5.
#pragma once

#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Cholesky>

#include "fusion/twin_estimator.h"
#include "sensors/truth_state.h"

namespace twinspin::testing {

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

/// NEES of the estimator's 27 states (the bank's combined estimate and covariance) against
/// the truth row at the filter's own time.
inline double nees_27(const TwinEstimator& est, const TruthRow& tc, const TruthConstants& c) {
  const StateVec err = est.bank().model_state() - true_state(tc, c);
  const StateMat P = est.bank().covariance().topLeftCorner<state::kN, state::kN>();
  return err.dot(P.ldlt().solve(err));
}

/// Prints the run-averaged NEES at each snapshot time and returns whether every one lies in
/// the 95 % band of chi2(27 runs) / runs; `bad` gets the first snapshot outside (or -1).
inline bool anees_within_band(const char* label, const std::vector<double>& nees_sums, const std::vector<double>& times,
                              int runs, int& bad) {
  const MeanChi2Band band = mean_chi2_band(27.0, runs);
  bad = -1;
  for (std::size_t j = 0; j < times.size(); ++j) {
    const double anees = nees_sums[j] / runs;
    std::printf("%s ANEES at t = %.0f s: %.2f (95 %% band %.2f .. %.2f)\n", label, times[j], anees, band.lo, band.hi);
    if (bad < 0 && !(anees > band.lo && anees < band.hi)) bad = static_cast<int>(j);
  }
  return bad < 0;
}

}  // namespace twinspin::testing
