// The tilt (gravity) update of the attitude-error states psi (MODEL.md §6: "accelerometer
// levelling of pitch and roll when the vehicle is not accelerating"; docs/filter.md,
// "Tilt from gravity").
//
// The computed specific force in n, f^_n = C^_b_n f_b with C^_b_n = (E + [[psi]]) C_b_n,
// is gravity's [0, 0, g] on a vehicle that does not accelerate, so its horizontal part
// measures the tilt part of psi:
//     z = (mean f^_n)_EN = h(psi) + n,   h(psi) = ((E + [[psi]]) [0, 0, g])_EN = g [psi_N, -psi_E],
// n = the accelerometers' white noise averaged over the interval plus an allowance for
// what the model leaves out (acceleration, the accelerometer biases' residual).
// Acceleration is rejected as x-io Fusion does: the angle between f^_n and the vertical
// beyond a threshold (here also the 2-dof NIS) ignores the interval; a trigger counts up by
// the interval when rejected and down by nine intervals when accepted, and reaching the
// recovery period takes the disagreement for an attitude error (the tilt covariance is
// widened to explain it, then the update is made).
#pragma once

#include <array>

#include "fusion/frames.h"
#include "fusion/state_layout.h"
#include "fusion/units.h"

namespace twinspin {

struct GravityUpdateOptions {
  bool enabled = true;
  /// The specific force in n is averaged over this long per update, s.
  double interval = 1.0;
  /// Used only when | |mean f| - g | stays below this, m/s^2 ...
  double gravity_tolerance = 0.1;
  /// ... and the body rate against n below this over the interval, rad/s.
  double max_rate = 30.0 * kDeg;
  /// x-io Fusion's acceleration rejection: an interval whose f^_n is more than this off
  /// the vertical is ignored, rad; while the vehicle is still (the stillness detector) more
  /// than max(rejection, 3 sigma_tilt), so that a still vehicle levels a large tilt error.
  double rejection = 1.0 * kDeg;
  /// Rejections this long without acceptances (net of nine per acceptance) start the
  /// recovery, s. Longer than the sustained accelerations to be ignored.
  double recovery_period = 120.0;
  /// 1-sigma per horizontal axis of what the mean specific force may carry beyond white
  /// noise (unmodelled acceleration, residual accelerometer bias), m/s^2.
  double accel_allowance = 0.05;
  /// Added (in quadrature) while the vehicle moves: the acceleration the rejection lets
  /// through (up to g x rejection) is not white, m/s^2.
  double moving_allowance = 0.1;
  /// The smallest tilt 1-sigma the updates may leave, rad: the accelerometer biases left
  /// after the alignment are constant in each sensor frame, not white, so gravity cannot
  /// tell the tilt better than they allow. The floor is the larger of this and the
  /// alignment fit's bias sigma / g (the levelling sigma without a fit).
  double tilt_sigma_floor = 0.05 * kDeg;
  /// No update while the attitude sigma (tilt or heading) is above this, rad: the
  /// small-angle model of psi no longer holds (after a long gap in motion).
  double max_attitude_sigma = 5.0 * kDeg;
  /// Gate on the 2-dof NIS of the horizontal innovation (13.8: 99.9 %).
  double nis_gate = 13.8;
};

/// The mean of the computed specific force f^_n over one interval, kept relative to the
/// attitude as it is corrected (no heap).
class GravityAccumulator {
 public:
  /// One sample: f^_n (m/s^2), the body rate against n (rad/s), the sample's interval dt
  /// (s) and the white-noise variance of f^_n per axis ((m/s^2)^2).
  void add(const Vec3& f_n, const Vec3& omega_nb_b, double dt, double variance);
  /// The attitude was corrected by psi_hat (C^_b_n <- (E - [[psi_hat]]) C^_b_n): so are the
  /// samples summed so far.
  void correct(const Vec3& psi_hat);
  void reset() { *this = GravityAccumulator{}; }
  [[nodiscard]] double span() const { return span_; }  // s of samples summed
  [[nodiscard]] int count() const { return n_; }
  [[nodiscard]] Vec3 mean() const { return n_ > 0 ? Vec3(sum_ / n_) : Vec3::Zero(); }
  /// White-noise variance of mean() per axis, (m/s^2)^2.
  [[nodiscard]] double mean_variance() const { return n_ > 0 ? variance_sum_ / (double(n_) * n_) : 0.0; }
  [[nodiscard]] double max_rate() const { return max_rate_; }

 private:
  Vec3 sum_ = Vec3::Zero();
  double variance_sum_ = 0.0;
  double span_ = 0.0;
  double max_rate_ = 0.0;
  int n_ = 0;
};

/// The two scalar rows of the tilt measurement at the psi estimate psi_hat.
struct TiltMeasurement {
  std::array<FilterRow, 2> H;                            // E, N rows (non-zero at kPsi only)
  Eigen::Vector2d innovation = Eigen::Vector2d::Zero();  // z - h(psi_hat), m/s^2
  Eigen::Matrix<double, 2, 3> H_psi;                     // the rows' psi block
};
/// z = (f_n_mean)_EN against h(psi_hat) = g [psi_N, -psi_E] (header).
TiltMeasurement tilt_measurement(const Vec3& f_n_mean, const Vec3& psi_hat, double g);
/// The exact measurement function (the rotation exp([[psi]]) instead of E + [[psi]]), for tests.
Eigen::Vector2d tilt_measurement_exact(const Vec3& psi, double g);

/// x-io Fusion's acceleration rejection with its recovery trigger, in seconds.
class AccelerationRejection {
 public:
  explicit AccelerationRejection(double recovery_period = 120.0)
      : period_(recovery_period), timeout_(recovery_period) {}
  /// One interval of dt s that the gates rejected or not; true when it is used: accepted,
  /// or rejected during a recovery (recovering() then says so).
  bool next(bool rejected, double dt);
  [[nodiscard]] bool recovering() const { return recovering_; }
  [[nodiscard]] double trigger() const { return trigger_; }
  void reset() { *this = AccelerationRejection(period_); }

 private:
  double period_;
  double timeout_;
  double trigger_ = 0.0;
  bool recovering_ = false;
};

}  // namespace twinspin
