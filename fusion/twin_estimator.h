// The dual-IMU estimator: the error filter of MODEL.md §5 plus the attitude of §6, fed
// one synchronised sample at a time. Pure math: the caller does the I/O.
//
// Timing. The filter needs smoothed readings that look half_window ahead (see
// reading_smoother.h), so it processes sample k - L when sample k arrives
// (L = half_window * rate). The attitude integrates the newest sample with the newest
// error estimates; the table angles at the newest sample are the filter's angles at
// k - L carried forward by the table rates of the samples since (MODEL.md §5 notes).
//
// Attitude variants (MODEL.md §6):
//  * kThesisImuB: body rate = C_delta^T (C~_pB_b J^_B - [phiB_dot, 0, 0]) with
//    J^_B = (E - C^_B)(J_B - eps^_B) and phiB_dot the filter's table rate.
//  * kBothImus: x_b from IMU A, y_b from IMU B, z_b the mean of both — each IMU about
//    its non-rotating axes, so no table rate enters those axes.
// Initial attitude: pitch and roll from the mean specific force of both IMUs over the
// first level_duration seconds (the vehicle is still), heading given.
#pragma once

#include <cstdint>

#include "fusion/attitude.h"
#include "fusion/error_filter.h"
#include "fusion/estimate.h"
#include "fusion/reading_smoother.h"

namespace twinspin {

enum class RateSource { kThesisImuB, kBothImus };

struct EstimatorOptions {
  ErrorFilterOptions filter;
  AttitudeOptions attitude;
  RateSource rate_source = RateSource::kBothImus;
  /// Half width of the fit window for the readings inside F, s; 0 = raw readings in F.
  double smoothing_half_window = 0.25;
  /// Still period at the start averaged for levelling, s.
  double level_duration = 10.0;
  double latitude = 59.94 * kDeg;  // rad
  double height = 0.0;             // m
  double initial_heading = 0.0;    // rad
};

/// Counters for health and for the tools' reports.
struct EstimatorStats {
  std::uint64_t samples = 0;
  std::uint64_t invalid_samples = 0;  // a sample with an IMU flagged or non-finite
  std::uint64_t filter_steps = 0;
  std::uint64_t pseudo_updates = 0;
  double nis_sum = 0.0;               // sum of the pseudo-measurement NIS
};

class TwinEstimator {
 public:
  explicit TwinEstimator(const EstimatorOptions& options = {});

  /// Feeds one sample (strictly increasing t). Returns true when `out` holds the
  /// estimate at sample.t (false only during levelling; `out` then has mode alignment
  /// and the error states, but no attitude).
  bool process(const SyncedSample& sample, Estimate& out);

  [[nodiscard]] const ErrorFilter& filter() const { return filter_; }
  [[nodiscard]] const EstimatorStats& stats() const { return stats_; }
  [[nodiscard]] const EstimatorOptions& options() const { return options_; }
  /// The last step's report of the error filter.
  [[nodiscard]] const StepReport& last_report() const { return last_report_; }
  /// Lag of the error filter behind the newest sample, samples.
  [[nodiscard]] std::size_t lag() const { return lag_; }

 private:
  void run_filter();
  void advance_head(const SyncedSample& s, double dt);
  Vec3 body_rate(const SyncedSample& s, const Eigen::Vector2d& phi_mid, const Eigen::Vector2d& phi_rate) const;
  Vec3 body_specific_force(const SyncedSample& s, const Eigen::Vector2d& phi) const;

  EstimatorOptions options_;
  ErrorFilter filter_;
  SampleWindow window_;
  RingBuffer<Eigen::Vector2d, kMaxSmoothingWindow> increments_;  // head table-angle increments
  std::size_t lag_ = 0;
  bool filter_started_ = false;
  bool nominal_dt_known_ = false;
  Eigen::Vector2d head_phi_ = Eigen::Vector2d::Zero();
  Vec3 last_omega_ = Vec3::Zero();
  AttitudeIntegrator attitude_;
  bool levelled_ = false;
  double level_start_t_ = 0.0;
  Vec3 level_sum_f_ = Vec3::Zero();
  std::uint64_t level_n_ = 0;
  StepReport last_report_;
  EstimatorStats stats_;
};

}  // namespace twinspin
