// Everything the rig simulator can be told, with the defaults of MODEL.md (Table 1, §1,
// §10) in the struct. SI units inside: s, Hz, rad, rad/s, m/s^2, m; each field says its
// unit. Degrees appear only in the comments.
#pragma once

#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <vector>

#include "fusion/units.h"
#include "motor/modulation_law.h"
#include "sensors/sim/encoder_model.h"
#include "sensors/sim/motion_profile.h"
#include "sensors/sim/sensor_errors.h"

namespace twinspin::sim {

struct SimOptions {
  // ---- run -------------------------------------------------------------------------
  std::uint64_t seed = 1;
  double duration = 3600.0;  // s; rows at t_k = k / rate_hz, k = 1 .. floor(duration rate_hz)
  double rate_hz = 100.0;    // Hz, in [100, 1000]

  // ---- site and motion -------------------------------------------------------------
  double lat = 59.94 * kDeg;  // rad, geodetic latitude at t = 0 (|lat| < 89 deg)
  double lon = 0.0;           // rad
  double height = 0.0;        // m above the ellipsoid
  ProfileOptions profile;     // body motion (motion_profile.h); default: the paper scenario

  // ---- tables (MODEL.md §1): both phi = (pi/2) sin(2 pi t / 20 s) -------------------
  motor::ModulationLaw table_a{};  // kind, amplitude (rad), period (s), rate (rad/s), phase (rad)
  motor::ModulationLaw table_b{};  // table B's phase offset: table_b.phase

  // ---- sensor errors ---------------------------------------------------------------
  /// false: ideal sensors — no constant errors, no bias or bias walk, no white noise, no
  /// encoder error or quantisation; every field below is then ignored (the random streams
  /// are still drawn, so the other sources stay as they were).
  bool errors_enabled = true;
  ImuErrorSigmas error_sigmas;      // 1-sigma of the constant draws, both IMUs (Table 1)
  double delta_sigma = 1.0 * kDeg;  // rad, assembly angle delta of table B about z_b
  /// Explicit constant errors instead of the draws (the draws still happen).
  std::optional<ImuErrors> imu_a_errors;
  std::optional<ImuErrors> imu_b_errors;
  std::optional<double> delta;  // rad

  /// Bias random-walk intensity theta, rad/s^2/sqrt(Hz) = rad/s^(3/2) (default
  /// 6e-4 deg/s^2/sqrt(Hz)): d eps/dt = theta w, so eps_k - eps_{k-1} ~ N(0, theta^2 dt) per axis.
  double theta = 6e-4 * kDeg;
  /// A step of theta (a temperature step changes MEMS drift): from theta_step_time on
  /// (s; infinity = never) the intensity is theta_after_step.
  double theta_step_time = std::numeric_limits<double>::infinity();
  double theta_after_step = 6e-4 * kDeg;

  /// White noise per sample at noise_reference_rate_hz, per axis: gyro rad/s (default
  /// 0.033 deg/s), accelerometer m/s^2 (default 0.056). At rate f the simulator uses
  /// sigma sqrt(f / noise_reference_rate_hz) (constant noise density).
  Vec3 gyro_noise_a = Vec3::Constant(0.033 * kDeg);
  Vec3 gyro_noise_b = Vec3::Constant(0.033 * kDeg);
  Vec3 accel_noise_a = Vec3::Constant(0.056);
  Vec3 accel_noise_b = Vec3::Constant(0.056);
  double noise_reference_rate_hz = 100.0;  // Hz

  /// Encoders: white noise per reading (rad, default 0.036 deg; an angle error, NOT scaled
  /// with the sample rate), quantisation step (rad, 2 pi / 10000; 0 = none) and the
  /// systematic harmonic error dphi0(phi) (default none).
  double encoder_noise = 0.036 * kDeg;
  double encoder_resolution = kEncoderResolution;
  std::vector<EncoderHarmonic> encoder_harmonics_a;
  std::vector<EncoderHarmonic> encoder_harmonics_b;

  double temperature = 25.0;  // degC, both IMUs at t = 0
  /// Temperature ramp, degC/s (both IMUs): T(t) = temperature + temperature_rate t.
  double temperature_rate = 0.0;
  /// Gyro bias temperature coefficient per axis, rad/s/degC: the bias gains
  /// k (T(t) - temperature) on top of its random walk (truth bias columns include it).
  Vec3 gyro_temp_coeff_a = Vec3::Zero();
  Vec3 gyro_temp_coeff_b = Vec3::Zero();

  // ---- numerics --------------------------------------------------------------------
  /// Gauss-Legendre 3-node sub-intervals per sample interval for the interval means.
  /// Error of the mean on one sub-interval of length h: 4.96e-7 h^6 max|f^(6)|; for a
  /// component A sin(w t), 4.96e-7 A (w h)^6. At 100 Hz with 2 pieces (h = 5 ms) even
  /// w = 20 rad/s (table spinning at 3 rev/s, far above the paper's 0.5 rad/s) and A = 20 rad/s
  /// gives 1e-11 rad/s; the paper's motion (w < 2 rad/s) gives < 1e-19. Profile
  /// breakpoints (rate steps) split the interval, so they cost no accuracy.
  int quadrature_subintervals = 2;
};

/// Throws std::invalid_argument whose message starts with the field's name
/// (e.g. "rate_hz: must be in [100, 1000] Hz, got 50").
void validate(const SimOptions& options);

}  // namespace twinspin::sim
