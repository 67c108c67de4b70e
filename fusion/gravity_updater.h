// The tilt (gravity) update as TwinEstimator runs it once the attitude runs (MODEL.md §6;
// docs/filter.md, "Tilt from gravity"; the measurement in gravity_update.h): the computed
// specific force f^_n summed over an interval, then one gated update of the filters' psi
// states with x-io Fusion's acceleration rejection and recovery.
#pragma once

#include <cstdint>

#include "fusion/gravity_update.h"
#include "fusion/grid_bank.h"

namespace twinspin {

/// What the updates did (EstimatorStats has the same counters).
struct GravityUpdateCounts {
  std::uint64_t used = 0;       // intervals used
  std::uint64_t skipped = 0;    // not level enough, turning too fast, attitude lost, at the floor
  std::uint64_t rejected = 0;   // acceleration
  std::uint64_t recovered = 0;  // used in a recovery
};

class GravityUpdater {
 public:
  /// gravity: normal gravity at the site, m/s^2.
  GravityUpdater(const GravityUpdateOptions& options, double gravity);

  /// The attitude starts: a new interval, the rejection trigger cleared.
  void restart();
  /// A new interval (a gap).
  void reset_interval() { sum_.reset(); }
  /// One sample of the attitude: f^_n (m/s^2), the body rate against n (rad/s), its
  /// interval (s) and the white-noise variance of f^_n per axis ((m/s^2)^2).
  void add(const Vec3& f_n, const Vec3& omega_nb_b, double dt, double variance) {
    sum_.add(f_n, omega_nb_b, dt, variance);
  }
  /// The attitude was corrected by psi_hat: so are the samples summed so far.
  void correct(const Vec3& psi_hat) { sum_.correct(psi_hat); }
  /// An interval is complete (and the update enabled).
  [[nodiscard]] bool due() const { return options_.enabled && sum_.span() >= options_.interval; }
  /// The update of every filter in bank from the interval's mean, which then starts anew.
  /// still: the stillness verdict; alignment_floor: the tilt 1-sigma the alignment's
  /// accelerometer biases allow (rad; the larger of it and the options' floor is used).
  void update(GridBank& bank, bool still, double alignment_floor);
  [[nodiscard]] const GravityUpdateCounts& counts() const { return counts_; }

 private:
  GravityUpdateOptions options_;
  double gravity_;
  GravityAccumulator sum_;  // f^_n since the last tilt update
  AccelerationRejection rejection_;
  GravityUpdateCounts counts_;
};

}  // namespace twinspin
