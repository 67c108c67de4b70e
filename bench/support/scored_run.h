// The run-and-score loop of the accuracy benchmarks: the estimator over a simulated run,
// the six bias errors summed from 100 s on, the attitude error at the end; and the bias
// RMS over runs that the tables print.
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

#include "bench/support/simulated_runs.h"
#include "fusion/frames.h"
#include "fusion/twin_estimator.h"

namespace twinspin::bench {

inline constexpr double kScoreFrom_s = 100.0;  // bias errors count from this truth time on

/// What every run is scored on; a benchmark's result struct derives from it.
struct Score {
  double bias_sq[6] = {};  // sums of squared bias errors (eps_A, eps_B) over t >= kScoreFrom_s, (rad/s)^2
  std::size_t bias_n = 0;  // steps in those sums
  double att_err[3] = {};  // heading, pitch, roll error at the end, rad
};

/// Runs est over d (e: the last estimate on return) and scores it; after each step calls
/// each(k, e) with the sample index, for what a benchmark measures besides.
template <class Each>
Score run_and_score(TwinEstimator& est, const SimulatedRun& d, Estimate& e, Each&& each) {
  Score sc;
  for (std::size_t k = 0; k < d.samples.size(); ++k) {
    est.process(d.samples[k], e);
    if (d.truth[k].t >= kScoreFrom_s) {
      add_bias_errors(e, d.truth[k], sc.bias_sq);
      ++sc.bias_n;
    }
    each(k, e);
  }
  const TruthRow& tr = d.truth.back();
  sc.att_err[0] = wrap_pi(e.euler.heading - tr.euler.heading);
  sc.att_err[1] = wrap_pi(e.euler.pitch - tr.euler.pitch);
  sc.att_err[2] = wrap_pi(e.euler.roll - tr.euler.roll);
  return sc;
}

/// RMS over all runs of the biases first .. first+count-1 of sums (Score::bias_sq or a
/// benchmark's own array of the same kind), rad/s.
template <class R>
double bias_rms(const std::vector<R>& rs, int first, int count, double (R::*sums)[6] = &R::bias_sq) {
  double s = 0.0;
  std::size_t n = 0;
  for (const R& r : rs) {
    for (int i = first; i < first + count; ++i) s += (r.*sums)[i];
    n += static_cast<std::size_t>(count) * r.bias_n;
  }
  return std::sqrt(s / static_cast<double>(n));
}

}  // namespace twinspin::bench
