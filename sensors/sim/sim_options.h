// Everything the rig simulator can be told, with the defaults of MODEL.md (Table 1, §1,
// §10) in the struct. SI units inside: s, Hz, rad, rad/s, m/s^2, m; each field says its
// unit. Degrees appear only in the comments.
#pragma once

#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <string_view>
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

  // ---- real-rig errors (MODEL.md §11), all off by default (the thesis' model) --------
  // Not switched by errors_enabled (that is the Table 1 errors): each is off at 0, so a
  // run may have ideal sensors and one of these alone. Each has its own random stream.
  /// Gyro g-sensitivity: J_kappa += G_kappa f_kappa (kappa = A, B), f_kappa the specific
  /// force in that IMU's accelerometer (platform) frame, without its bias and noise. Every
  /// entry of G_A, G_B is drawn N(0, sigma^2) from the seed; rad/s per m/s^2
  /// (1 deg/s/g = kDeg / 9.80665).
  double gyro_g_sensitivity_sigma = 0.0;
  std::optional<Mat3> gyro_g_sensitivity_a;  // explicit G_A (row: gyro axis, column: force axis)
  std::optional<Mat3> gyro_g_sensitivity_b;  // explicit G_B
  /// Time offset of IMU B, s (positive: its data is later than its stamp): the row stamped
  /// t_k carries IMU B's gyro and accelerometer means over (t_{k-1} + tau(t_{k-1}),
  /// t_k + tau(t_k)], tau(t) = time_offset_b + time_offset_b_drift t; IMU A's and the
  /// encoders' stay at t_k. |tau| <= 1 s over the run.
  double time_offset_b = 0.0;        // s, tau at t = 0
  double time_offset_b_drift = 0.0;  // s/s (1e-6 = 1 ppm), |drift| <= 1e-3
  /// Micro-step ripple of both tables: the true angle (felt by the IMU, seen by the
  /// encoder) gains a sin(2 pi f t_law + p), t_law the table law's running time (the ripple
  /// holds while a table is stopped; none on a `stopped` law), p = 0 for table A and pi/2
  /// for table B.
  double table_ripple_amplitude = 0.0;   // rad, a (<= 1 deg; 0 = none)
  double table_ripple_frequency = 40.0;  // Hz, f, in (0, 500]

  // ---- numerics --------------------------------------------------------------------
  /// Gauss-Legendre 3-node sub-intervals per sample interval for the interval means.
  /// Error of the mean on one sub-interval of length h: 4.96e-7 h^6 max|f^(6)|; for a
  /// component A sin(w t), 4.96e-7 A (w h)^6. At 100 Hz with 2 pieces (h = 5 ms) even
  /// w = 20 rad/s (table spinning at 3 rev/s, far above the paper's 0.5 rad/s) and A = 20 rad/s
  /// gives 1e-11 rad/s; the paper's motion (w < 2 rad/s) gives < 1e-19. Profile
  /// breakpoints (rate steps) split the interval, so they cost no accuracy.
  /// With table ripple the simulator uses more, so that 2 pi f h <= 0.25: the ripple's
  /// rate term is integrated exactly, the rest sees the ripple through the angle a, with
  /// an error of 4.96e-7 0.25^6 a |x| = 1.2e-10 a |x| for a term x (|omega|, |f|).
  int quadrature_subintervals = 2;
};

/// Presets of the real-rig errors above (`--rig`): paper = all off (the thesis' model);
/// realistic = G sigma 0.05 deg/s/g per entry, tau_b 2 ms, table ripple 0.01 deg at 40 Hz.
enum class RigPreset { kPaper, kRealistic };
[[nodiscard]] std::string_view to_string(RigPreset preset);
/// "paper", "realistic"; nullopt for anything else.
[[nodiscard]] std::optional<RigPreset> rig_preset_from_string(std::string_view name);
/// Sets the real-rig error fields of `options` to the preset's values (the others stay).
void apply_rig_preset(SimOptions& options, RigPreset preset);

/// The real-rig errors as a user gives them (twinspin-sim's options, the daemon config's
/// sim: keys): a preset and single values that override it, in the units of the names.
struct RigErrorSettings {
  RigPreset preset = RigPreset::kPaper;
  std::optional<double> g_sensitivity_dpsg;       // deg/s/g, sigma per entry of G_A, G_B
  std::optional<double> time_offset_b_ms;         // ms
  std::optional<double> time_offset_b_drift_ppm;  // ppm (us per s)
  std::optional<double> table_ripple_deg;         // deg
  std::optional<double> table_ripple_hz;          // Hz
  /// The preset, then the single values, into the options' SI fields.
  void apply(SimOptions& options) const;
};

/// Throws std::invalid_argument whose message starts with the field's name
/// (e.g. "rate_hz: must be in [100, 1000] Hz, got 50").
void validate(const SimOptions& options);

}  // namespace twinspin::sim
