// The alignment of MODEL.md §8 (docs/modes.md, "Alignment"): with the vehicle still,
// pitch and roll levelled from the mean specific force in body axes and — with both tables
// turning — the accelerometer biases fitted with the tilt (accel_bias_alignment.h); the
// heading given (config, command, magnetometer). Motion voids what was averaged. It ends
// by itself or on command (alignment_options.h); TwinEstimator then starts the attitude
// from start() and the filters' psi states with its covariance.
//
// Pure bookkeeping of the still samples: the caller gives each sample's body specific
// force and table angles, the stillness verdict, and the filters' delta with its sigma
// (the fit's prior, accel_bias_alignment.h).
#pragma once

#include <cstdint>
#include <optional>

#include "fusion/accel_bias_alignment.h"
#include "fusion/alignment_options.h"
#include "fusion/error_prior.h"
#include "fusion/frames.h"
#include "fusion/stillness_detector.h"
#include "fusion/synced_sample.h"

namespace twinspin {

/// What the alignment takes from EstimatorOptions (twin_estimator.h explains each).
struct AlignmentSettings {
  AlignmentOptions when;
  double level_duration = 10.0;           // s
  double level_tilt_sigma = 0.05 / 9.81;  // rad
  bool align_accelerometers = true;
  double accel_noise_100hz = 0.056;  // m/s^2
  double heading = 0.0;              // rad
  double heading_sigma = kDeg;       // rad
};

/// The filters' delta and its 1-sigma (rad): the accelerometer fit's prior.
struct DeltaPrior {
  double delta = 0.0;
  double sigma = 0.0;
};

/// The attitude the alignment ends with and the psi covariance it starts (rad, rad^2).
struct AlignedAttitude {
  Euler attitude;
  double tilt_variance = 0.0;
  double heading_variance = 0.0;
};

/// The largest accelerometer-bias 1-sigma of a fit, m/s^2.
[[nodiscard]] double accel_bias_sigma(const AccelAlignment& fit);

class Alignment {
 public:
  /// prior: its accelerometer biases are used until a fit replaces them.
  Alignment(const AlignmentSettings& settings, const std::optional<ErrorPrior>& prior);

  /// The nominal sample interval is known (s): the accelerometer noise per sample at that rate.
  void set_sample_interval(double dt);
  /// One sample while aligning: s, its specific force in body axes at the head table angles
  /// (m/s^2), the table angles at its interval's middle (rad), whether it has an interval
  /// (a previous sample, no gap), the stillness verdict and the filters' delta. True when
  /// the alignment may end by itself now (the caller then calls finish()).
  bool add(const SyncedSample& s, const Vec3& f_ib_b, const Eigen::Vector2d& phi_mid, bool interval,
           const Stillness& still, const DeltaPrior& delta);
  /// Ends the alignment: the attitude to start from, the fit's biases applied when it is
  /// usable (fit_usable()).
  AlignedAttitude finish(const DeltaPrior& delta);
  /// Why a commanded end is refused now (finished = false with the reason), or that it may
  /// end (finished = true; the caller then calls finish()).
  [[nodiscard]] AlignmentVerdict may_finish(const Stillness& still) const;
  /// A new alignment (realign): with the given heading and its sigma, or the one it had.
  void restart(std::optional<double> heading, double heading_sigma);
  /// A heading from another source (rad) for the end; false (ignored) when not aligning.
  bool set_heading(double heading, double heading_sigma);

  [[nodiscard]] bool aligning() const { return aligning_; }
  /// Where it stands at time t (s, the newest sample).
  [[nodiscard]] AlignmentProgress progress(const Stillness& still, double t, const DeltaPrior& delta) const;
  /// Pitch and roll from the mean specific force so far, the given heading.
  [[nodiscard]] Euler levelled_attitude() const;
  /// The prior sigmas of levelled_attitude() (heading, tilt), rad.
  [[nodiscard]] Euler levelled_sigma() const;
  /// The tilt variance of levelled_attitude() now, rad^2: the levelling's (accelerometer
  /// bias) plus the white noise left in the mean so far; 0 before the first still sample.
  [[nodiscard]] double levelled_tilt_variance() const;
  [[nodiscard]] double heading() const { return settings_.heading; }
  [[nodiscard]] double heading_sigma() const { return settings_.heading_sigma; }
  [[nodiscard]] double level_tilt_sigma() const { return settings_.level_tilt_sigma; }
  /// The accelerometer fit at the last end (ok = its biases are in use).
  [[nodiscard]] const AccelAlignment& fit() const { return fit_; }
  /// The accelerometer biases in use (the prior's until a fit is used), m/s^2.
  [[nodiscard]] const Vec3& accel_bias_a() const { return accel_bias_a_; }
  [[nodiscard]] const Vec3& accel_bias_b() const { return accel_bias_b_; }

 private:
  /// Why it cannot end whatever its sigmas (not aligning, stillness unknown, vehicle
  /// moving); kReady when it is not blocked.
  [[nodiscard]] AlignmentWait blocked(const Stillness& still) const;
  void restart_levelling();
  [[nodiscard]] AccelAlignment accel_fit(const DeltaPrior& delta) const;
  [[nodiscard]] bool fit_usable(const AccelAlignment& fit) const;

  AlignmentSettings settings_;
  bool aligning_ = true;
  double level_start_t_ = 0.0;  // s, the first still sample of this levelling
  Vec3 level_sum_f_ = Vec3::Zero();
  std::uint64_t level_n_ = 0;
  double accel_sample_variance_;  // (m/s^2)^2, one accelerometer sample per axis at the sample rate
  AccelBiasAlignment accel_align_;
  AccelAlignment fit_;
  Vec3 accel_bias_a_ = Vec3::Zero(), accel_bias_b_ = Vec3::Zero();
};

}  // namespace twinspin
