// Attitude integration (MODEL.md §6) in the conventions of MODEL.md §2 / fusion/frames.h.
//
// Frames: q_a_b rotates a-coordinates into b (q_a_b.toRotationMatrix() == C_a_b).
//  * Body against inertial space: dC_b_i/dt = C_b_i [[omega_ib_b]], hence over one
//    interval C_b_i(k) = C_b_i(k-1) exp([[phi_k]]), i.e. q_b_i <- q_b_i ⊗ exp(phi_k)
//    (the increment is on the RIGHT because it is resolved in body axes).
//  * Navigation frame: dC_n_i/dt = C_n_i [[omega_in_n]], omega_in_n = omega_ie_n +
//    omega_en_n, hence q_n_i <- q_n_i ⊗ exp(omega_in_n dt).
//  * C_b_n = C_i_n C_b_i = C_n_i^T C_b_i, hence q_b_n = q_n_i^* ⊗ q_b_i.
// The inertial frame is defined as the n frame at init() (q_n_i = identity then).
#include "fusion/attitude.h"

#include <cmath>

#include "fusion/earth.h"

namespace twinspin {

namespace {

void renormalise(Quat& q) {
  q.normalize();
  // Keep the scalar part non-negative: the same rotation, and a stable sign for users
  // that compare or interpolate quaternions.
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
}

}  // namespace

AttitudeIntegrator::AttitudeIntegrator(const AttitudeOptions& options) : options_(options) {}

void AttitudeIntegrator::init(const Quat& q_b_n, double lat, double h, const Vec3& v_n) {
  // Inertial frame := n frame at start, so q_n_i = identity and q_b_i = q_b_n (§6).
  q_n_i_ = Quat::Identity();
  q_b_i_ = q_b_n;
  renormalise(q_b_i_);
  prev_dtheta_.setZero();
  have_prev_ = false;
  lat_ = lat;
  lon_ = 0.0;
  h_ = h;
  set_velocity(v_n);
}

void AttitudeIntegrator::set_velocity(const Vec3& v_n) {
  switch (options_.velocity_source) {
    case AttitudeOptions::VelocitySource::kNone: v_n_.setZero(); break;
    case AttitudeOptions::VelocitySource::kAccelerometers:
      // Height is held: the vertical channel is not integrated (see step()).
      v_n_ = Vec3(v_n.x(), v_n.y(), 0.0);
      break;
    case AttitudeOptions::VelocitySource::kExternal: v_n_ = v_n; break;
  }
}

void AttitudeIntegrator::step(const Vec3& omega_ib_b, const Vec3& f_ib_b, double dt) {
  if (!(dt > 0.0)) return;  // also rejects NaN

  const Quat q_b_n_old = q_b_n();

  // --- Body against inertial space, two-sample coning correction (MODEL.md §6). -----
  // omega_ib_b is the interval mean over (t_{k-1}, t_k], so omega*dt is the exact
  // integral of the rate; the cross term restores the non-commutativity (Savage's
  // two-sample algorithm, phi_k = dtheta_k + 1/12 dtheta_{k-1} x dtheta_k).
  const Vec3 dtheta = omega_ib_b * dt;
  Vec3 phi = dtheta;
  if (options_.coning_correction && have_prev_) phi += prev_dtheta_.cross(dtheta) / 12.0;
  prev_dtheta_ = dtheta;
  have_prev_ = true;
  q_b_i_ = q_b_i_ * quat_from_rotvec(phi);
  renormalise(q_b_i_);

  // --- Navigation frame against inertial space: Earth rate + transport rate. ---------
  // omega_in_n is evaluated at the mid-interval latitude and velocity (second order); for
  // that the velocity and position are advanced first, with a predicted q_n_i for the
  // mid-interval attitude (the n frame turns by ~1e-6 rad per step, so predicting it with
  // the start-of-interval rate is more than accurate enough there).
  const Vec3 v_old = v_n_;
  if (options_.velocity_source == AttitudeOptions::VelocitySource::kAccelerometers) {
    const Vec3 omega_in_start = earth::omega_ie_n(lat_) + earth::omega_en_n(lat_, h_, v_n_);
    Quat q_n_i_pred = q_n_i_ * quat_from_rotvec(omega_in_start * dt);
    renormalise(q_n_i_pred);
    Quat q_b_n_new = q_n_i_pred.conjugate() * q_b_i_;
    renormalise(q_b_n_new);
    integrate_velocity(q_b_n_old.slerp(0.5, q_b_n_new), f_ib_b, dt);
  }
  advance_frame(v_old, dt);
}

void AttitudeIntegrator::coast(const Vec3& omega_nb_b, double dt) {
  if (!(dt > 0.0)) return;
  // C_b_n turns by omega_nb_b dt about body axes (on the right, as in step()); q_b_i
  // follows from the advanced n frame: q_b_i = q_n_i ⊗ q_b_n. No reading, no coning.
  Quat q_b_n_new = q_b_n() * quat_from_rotvec(omega_nb_b * dt);
  renormalise(q_b_n_new);
  advance_frame(v_n_, dt);
  q_b_i_ = q_n_i_ * q_b_n_new;
  renormalise(q_b_i_);
  prev_dtheta_.setZero();
  have_prev_ = false;
}

void AttitudeIntegrator::advance_frame(const Vec3& v_old, double dt) {
  const Quat q_n_i_old = q_n_i_;
  const double lat_old = lat_;
  if (options_.velocity_source != AttitudeOptions::VelocitySource::kNone) {
    // Trapezoidal position update with the radii of curvature (earth.h); height is held
    // in every mode (the transport rate hardly depends on it).
    const Vec3 v_mean = 0.5 * (v_old + v_n_);
    const double r_phi = earth::meridian_radius(lat_) + h_;
    const double r_lambda = earth::prime_vertical_radius(lat_) + h_;
    lat_ += v_mean.y() / r_phi * dt;
    lon_ += v_mean.x() / (r_lambda * std::cos(0.5 * (lat_old + lat_))) * dt;
  }
  const double lat_mid = 0.5 * (lat_old + lat_);
  const Vec3 v_mid = 0.5 * (v_old + v_n_);
  Vec3 omega_en = earth::omega_en_n(lat_mid, h_, v_mid);
  if (options_.velocity_source == AttitudeOptions::VelocitySource::kAccelerometers &&
      !options_.vertical_transport_from_accelerometers)
    omega_en.z() = 0.0;  // see AttitudeOptions::vertical_transport_from_accelerometers
  const Vec3 omega_in_n = earth::omega_ie_n(lat_mid) + omega_en;
  q_n_i_ = q_n_i_old * quat_from_rotvec(omega_in_n * dt);
  renormalise(q_n_i_);
}

void AttitudeIntegrator::integrate_velocity(const Quat& q_b_n_mid, const Vec3& f_ib_b, double dt) {
  // dv_n/dt = C_b_n f_ib_b + g_n - (2 omega_ie_n + omega_en_n) x v_n (horizontal
  // channels; vertical velocity held at 0), with the interval-mean specific force
  // resolved with the mid-interval attitude (body and n frame both turn in the interval).
  const Vec3 a_n = q_b_n_mid * f_ib_b + earth::gravity_n(lat_, h_);
  // Coriolis and transport terms at the mid-interval velocity (explicit midpoint rule,
  // second order; a predictor without them would leave a bias of order Omega^2 v dt).
  const Vec3 w_ie2 = 2.0 * earth::omega_ie_n(lat_);
  Vec3 v_dot0 = a_n - (w_ie2 + earth::omega_en_n(lat_, h_, v_n_)).cross(v_n_);
  v_dot0.z() = 0.0;
  const Vec3 v_mid = v_n_ + 0.5 * dt * v_dot0;
  Vec3 v_dot = a_n - (w_ie2 + earth::omega_en_n(lat_, h_, v_mid)).cross(v_mid);
  v_dot.z() = 0.0;
  v_n_ += v_dot * dt;
  v_n_.z() = 0.0;
}

void AttitudeIntegrator::correct(const Vec3& psi_n) {
  // q_b_n' = exp(-psi) ⊗ q_b_n with q_b_n = q_n_i* ⊗ q_b_i, so q_b_i' = q_n_i ⊗ exp(-psi) ⊗ q_n_i* ⊗ q_b_i.
  q_b_i_ = (q_n_i_ * quat_from_rotvec(-psi_n) * q_n_i_.conjugate() * q_b_i_).normalized();
}

Quat AttitudeIntegrator::q_b_n() const {
  Quat q = q_n_i_.conjugate() * q_b_i_;
  renormalise(q);
  return q;
}

Euler AttitudeIntegrator::euler() const { return euler_from_q_b_n(q_b_n()); }

Euler level_from_accelerometers(const Vec3& f_ib_b, double heading) {
  // At rest f_ib_b = C_n_b (-g_n) = g * (row 3 of C_b_n)^T. With
  // C_b_n = R_z(-psi) R_x(theta) R_y(gamma) (MODEL.md §2) row 3 is
  // [-cos(theta) sin(gamma), sin(theta), cos(theta) cos(gamma)], so
  //   pitch = atan2(f_y, sqrt(f_x^2 + f_z^2)),   roll = atan2(-f_x, f_z).
  // The magnitude of f cancels; at pitch = ±90° roll is undefined and comes out 0.
  Euler e;
  e.heading = wrap_pi(heading);
  e.pitch = std::atan2(f_ib_b.y(), std::hypot(f_ib_b.x(), f_ib_b.z()));
  e.roll = std::atan2(-f_ib_b.x(), f_ib_b.z());
  return e;
}

}  // namespace twinspin
