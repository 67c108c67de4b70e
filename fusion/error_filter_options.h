// Tunable constants of the error filter (MODEL.md §5, §11), with the Table 1 defaults.
// SI units inside: rad, rad/s, rad/s/sqrt(Hz), rad/s^2/sqrt(Hz).
#pragma once

#include <numbers>

#include "fusion/frames.h"
#include "fusion/rate_model.h"
#include "fusion/units.h"

namespace twinspin {

struct ErrorFilterOptions {
  /// Gyro white-noise density per axis, rad/s/sqrt(Hz): Table 1's 0.033 °/s per sample
  /// at 100 Hz is 0.0033 °/s/sqrt(Hz). The per-sample sigma at interval dt is density/sqrt(dt).
  Vec3 gyro_noise_density_a = Vec3::Constant(0.033 * kDeg / 10.0);
  Vec3 gyro_noise_density_b = Vec3::Constant(0.033 * kDeg / 10.0);
  /// Encoder white noise (after calibration) and quantisation step, rad.
  double encoder_sigma = 0.036 * kDeg;
  double encoder_quantum = 2.0 * std::numbers::pi / 10000.0;
  /// Bias random-walk intensity theta, rad/s^2/sqrt(Hz): eps_dot = theta * w (MODEL.md §4).
  double theta = 6e-4 * kDeg;
  /// Initial 1-sigma of the error states (Table 1, "after turn-on alignment").
  double sigma_bias0 = 0.01 * kDeg;         // rad/s
  double sigma_scale0 = 0.002;              // diagonal of C
  double sigma_misalignment0 = 1.0 * kDeg;  // off-diagonal of C, rad
  double sigma_delta0 = 1.0 * kDeg;         // rad
  /// The real-rig errors of MODEL.md §11 (state_layout.h kGA .. kTau): the gyros'
  /// g-sensitivity G_A, G_B and IMU B's time offset tau, constants with these prior
  /// 1-sigma (0.05 deg/s/g per matrix entry, 5 ms). On by default: a real rig has these
  /// errors (a realistic rig loses ~100 deg of heading in 1 h without them,
  /// bench_rig_errors); the part of G common to both IMUs, which the gyro difference cannot
  /// see (MODEL.md §11), is held by the Earth-rate update while still (earth_rate_update.h).
  /// Off: the thesis' 27-state model (those states zero with zero covariance and skipped,
  /// as cheap as before they existed), for the comparisons with the thesis.
  bool rig_errors = true;
  double sigma_g_sensitivity0 = 0.05 * kDpsPerG;  // rad/s per m/s^2
  double sigma_time_offset0 = 5e-3;               // s
  /// The delta column of F (MODEL.md §5 notes): corrected (default) or as in the thesis.
  DeltaColumn delta_column = DeltaColumn::kCorrected;
  /// Account for the gyro noise that drives phiA, phiB and also enters the
  /// pseudo-measurement (MODEL.md §5 "Correlated noise"). Off only for comparison.
  bool correlated_noise = true;
  /// While a gyro row is missing the table angles are held and carried by the encoders;
  /// their variance grows by (held_rate_sigma dt)^2 per step (0.5 rad/s covers the
  /// modulation law's peak rate of 0.49 rad/s), rad/s.
  double held_rate_sigma = 0.5;
  /// Body rate for the attitude (MODEL.md §6); the attitude-error states follow it.
  RateSource rate_source = RateSource::kBothImus;
  /// GNSS-aided mode (MODEL.md §8, eq. (7)): white process noise of the velocity-error
  /// states, per horizontal axis: the accelerometer white noise (Table 1's 0.056 m/s^2 per
  /// sample at 100 Hz is 0.0056 m/s^2/sqrt(Hz)), and the part of the accelerometer biases
  /// that the turning tables modulate (20 s period) as white noise, m/s^2/sqrt(Hz): 0.06
  /// brings the psi NEES to its 3 dof on the simulator (tests/test_gnss_aided.cpp; 0.02
  /// gave 16, 0.04 gave 5.7).
  double accel_noise_density = 0.0056;
  double residual_accel_bias_density = 0.06;
  /// The body-axis bias states of the mean specific force (state_layout.h kDA): initial
  /// sigma when the aiding starts (the mean of two Table 1 biases of 0.05 m/s^2 keeps
  /// about 0.035), m/s^2, and their random walk, m/s^2/sqrt(s).
  double accel_bias_sigma0 = 0.035;
  double accel_bias_random_walk = 1e-3;
};

}  // namespace twinspin
