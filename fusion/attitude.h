// Attitude from the corrected body rate (MODEL.md §6).
//
// q_b_i (body against inertial space) is integrated from the body-rate increments with a
// two-sample coning correction; q_n_i (the ENU navigation frame against inertial space)
// from Earth rate plus transport rate; q_b_n = q_n_i^* ⊗ q_b_i. Velocity for the
// transport rate comes from outside (GNSS, truth) or from integrating the specific force
// (horizontal channels only; height is held).
#pragma once

#include "fusion/frames.h"

namespace twinspin {

struct AttitudeOptions {
  enum class VelocitySource { kNone, kAccelerometers, kExternal };
  bool coning_correction = true;
  VelocitySource velocity_source = VelocitySource::kAccelerometers;
  /// With kAccelerometers, whether the vertical transport rate v_E tan(lat) / R_lambda
  /// uses the integrated east velocity. Off by default: with the accelerometer biases
  /// not estimated (Table 1: 0.05 m/s^2) the unaided Schuler loop carries east-velocity
  /// errors of tens of m/s, which at 60° N turn into ~2 °/h of heading drift — more
  /// than dropping the term costs a vehicle moving east at 10 m/s (0.6 °/h). The
  /// horizontal terms stay: they close the Schuler loop that keeps the tilt bounded.
  bool vertical_transport_from_accelerometers = false;
};

class AttitudeIntegrator {
 public:
  explicit AttitudeIntegrator(const AttitudeOptions& options = {});

  /// Start at attitude q_b_n, position (lat rad, h m), velocity v_n (m/s ENU; ignored
  /// with kNone, vertical part dropped with kAccelerometers). Longitude starts at 0 (it is
  /// relative); the inertial frame is the n frame at this instant (q_n_i = identity).
  void init(const Quat& q_b_n, double lat, double h, const Vec3& v_n = Vec3::Zero());

  /// Advance over one interval of length dt (s) with the interval-mean inertial body
  /// rate omega_ib_b (rad/s) and interval-mean specific force f_ib_b (m/s^2, body axes;
  /// used only with VelocitySource::kAccelerometers). dt <= 0 (or NaN) is ignored.
  void step(const Vec3& omega_ib_b, const Vec3& f_ib_b, double dt);

  /// Advance over an interval without readings (a gap in the samples, MODEL.md §6): the
  /// body turns against the n frame at the constant rate omega_nb_b (rad/s, body axes; 0
  /// holds the attitude in n), the n frame with Earth and transport rate, the velocity is
  /// held and the position moves with it. dt <= 0 (or NaN) is ignored.
  void coast(const Vec3& omega_nb_b, double dt);

  /// External velocity (VelocitySource::kExternal), m/s ENU; held until the next call.
  /// With kAccelerometers it resets the integrated velocity (vertical part dropped);
  /// with kNone it has no effect (velocity stays zero).
  void set_velocity(const Vec3& v_n);
  /// Whether the vertical transport rate uses the integrated velocity (kAccelerometers;
  /// the option of that name): on while the velocity is aided (GNSS-aided mode).
  void set_vertical_transport(bool on) { options_.vertical_transport_from_accelerometers = on; }

  /// Remove a known attitude error psi (rad, n frame; the computed attitude is
  /// (E + [[psi]]) C_b_n of the true one): C_b_n <- (E - [[psi]]) C_b_n, exactly as the
  /// rotation exp(-psi) applied in the n frame.
  void correct(const Vec3& psi_n);
  [[nodiscard]] Quat q_b_n() const;
  [[nodiscard]] Euler euler() const;
  [[nodiscard]] const Vec3& v_n() const { return v_n_; }
  [[nodiscard]] double lat() const { return lat_; }
  /// Longitude travelled since init(), rad (integrated from v_n).
  [[nodiscard]] double lon() const { return lon_; }
  [[nodiscard]] double h() const { return h_; }

 private:
  /// Horizontal velocity update over dt with the mid-interval attitude (MODEL.md §6).
  void integrate_velocity(const Quat& q_b_n_mid, const Vec3& f_ib_b, double dt);
  /// Position (trapezoidal from v_old and the current velocity) and q_n_i over dt.
  void advance_frame(const Vec3& v_old, double dt);

  AttitudeOptions options_;
  Quat q_b_i_ = Quat::Identity();
  Quat q_n_i_ = Quat::Identity();
  Vec3 prev_dtheta_ = Vec3::Zero();  // previous body-rate increment, for coning
  bool have_prev_ = false;
  Vec3 v_n_ = Vec3::Zero();
  double lat_ = 0.0;
  double lon_ = 0.0;
  double h_ = 0.0;
};

/// Pitch and roll from the mean specific force f_ib_b (m/s^2, body axes) of a vehicle at
/// rest, with the given heading (rad): the initial attitude of MODEL.md §8.
Euler level_from_accelerometers(const Vec3& f_ib_b, double heading);

}  // namespace twinspin
