// The Earth-rate (zero-rate) update as TwinEstimator runs it (docs/filter.md, "Earth rate
// while still"; the measurement in earth_rate_update.h): after a filter step whose sample
// the stillness detector calls still, three whitened scalar updates of every filter in the
// bank, each NIS-gated (OpenVINS' zero-velocity updater is the pattern).
#pragma once

#include <cstdint>

#include "fusion/earth_rate_update.h"
#include "fusion/error_filter.h"
#include "fusion/grid_bank.h"

namespace twinspin {

/// What the updates did (EstimatorStats has the same counters): scalars used and gated out.
struct EarthRateUpdateCounts {
  std::uint64_t used = 0;
  std::uint64_t rejected = 0;
};

class EarthRateUpdater {
 public:
  /// filter: the error filters' options (gyro noise, rate source); latitude in rad; gravity
  /// the local normal gravity, m/s^2 (the still specific force of the readings).
  EarthRateUpdater(const EarthRateUpdateOptions& options, const ErrorFilterOptions& filter, double latitude,
                   double gravity);

  /// The update after the bank's step with input in (the step's readings; in.C_b_n the
  /// attitude the psi states refer to) on a still vehicle; nothing when not enabled.
  void update(GridBank& bank, const FilterInput& in);
  /// The update's three whitened measurements at the estimate x after such a step (its
  /// table angles at the end of the interval), as update() makes them for the bank's
  /// combined estimate; the covariance analysis makes them at the true state.
  [[nodiscard]] EarthRateMeasurement measurement(const FilterVec& x, const FilterInput& in) const;
  [[nodiscard]] bool enabled() const { return options_.enabled; }
  [[nodiscard]] const EarthRateUpdateCounts& counts() const { return counts_; }

 private:
  EarthRateUpdateOptions options_;
  ErrorFilterOptions filter_;
  double latitude_;
  double gravity_;
  EarthRateUpdateCounts counts_;
};

}  // namespace twinspin
