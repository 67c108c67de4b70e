// The error filter of MODEL.md §5: an EKF over the 27 states x = [phiA, phiB, C_A, eps_A,
// C_B, eps_B, delta], driven by the difference of the two IMUs' gyros, plus three
// attitude-error states psi (state_layout.h) of the attitude integrated from the
// corrected rates.
//
// Discrete-time formulation (docs/filter.md gives the derivation), one step per sample
// interval (t_{k-1}, t_k] of length dt:
//
//  * The gyro rows are interval means, so the table-angle equations are integrated over
//    the interval with the rate evaluated at the interval midpoint (explicit midpoint
//    rule): phi_mid = phi_{k-1} + dt/2 f(phi_{k-1}), phi_k = phi_{k-1} + dt f(phi_mid),
//    f = [-r_y, r_x] (rate_model.h). The error states are constant except the biases,
//    Wiener processes with Q_eps = theta^2 dt per axis.
//  * Attitude error: psi_k = psi_{k-1} + dt C_b_n (omega_used - omega(x)) with
//    omega(x) the corrected body rate of rate_model.h and omega_used the rate that was
//    integrated for this sample; so d psi_k / dx = -dt C_b_n d omega/dx.
//  * Transition Phi = I except the five rows phiA, phiB, psi (I + dt A there). Process
//    noise w = Gamma v on those rows from the gyro noise v ~ N(0, R_v),
//    R_v = diag(density^2 / dt): Gamma = dt [-G(2,:); G(1,:); C_b_n d omega/dv].
//  * Pseudo-measurement of the same interval: 0 = r_z + G(3,:) v at phi_mid. Its noise
//    e = G(3,:) v is the same v that drives w, so Cov(w, e) = s = Gamma R_v G(3,:)^T != 0
//    for per-axis noise (and always for psi). The update uses the exact gain for
//    correlated noise:  c = P^- H^T + s,  S = H P^- H^T + 2 H s + R_e,  K = c / S,
//    P = P^- - c c^T / S  (equivalent to decorrelating the dynamics).
//  * Encoder point samples at t_k: phi_m = phi_k + n, R = sigma_enc^2 + q^2/12,
//    independent of everything else; scalar updates after the pseudo-measurement.
//
//  * GNSS-aided mode (MODEL.md §8, eq. (7)), while in.velocity_active: the velocity
//    errors dV = [dV_E, dV_N] of the integrated velocity. With the computed specific
//    force f^_n = (E + [[psi]]) f_n:  dV_dot = (psi x f_n)_EN + Δa^n - 2 Omega_U e_z x dV,
//    i.e. dV_E_dot = psi_N f_U - psi_U f_N + 2 Omega_U dV_N,  dV_N_dot = psi_U f_E -
//    psi_E f_U - 2 Omega_U dV_E; and the transport rate of the erroneous velocity turns the
//    computed n frame, psi_dot += -Δω_in = [dV_N / R_phi, -dV_E / R_lambda,
//    -dV_E tan(lat) / R_lambda]. Process noise (accel_noise_density^2 +
//    residual_accel_bias_density^2) dt per axis. The residual specific-force bias b along
//    x_b, y_b (states kDA, random walk) adds (C_b_n [b; 0])_EN to dV_dot: that is the
//    Δa^n of eq. (7), which GNSS velocity cannot tell from tilt unless the heading changes.
//    Measurement: v_integrated - v_gnss = dV + n.
//    Inactive (autonomous): dV and b have zero mean and covariance, rows not propagated.
//
// Structure: only five rows of Phi (seven while aided) differ from I and Q touches only
// those and the bias states, so the covariance prediction costs five 32-element row
// products per column instead of a dense 32^3 product; the updates are rank-1. No heap
// allocation per step.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "fusion/covariance_kernels.h"
#include "fusion/error_filter_options.h"
#include "fusion/rate_model.h"
#include "fusion/state_layout.h"

namespace twinspin {

/// One interval's input to the filter.
struct FilterInput {
  double dt = 0.0;     // s, t_k - t_{k-1}
  RateReadings gyro;   // raw and F readings of (t_{k-1}, t_k]
  double enc_a = 0.0;  // rad, encoder A at t_k
  double enc_b = 0.0;
  bool gyro_valid = true;  // both IMUs' gyro rows usable
  // Without them, the IMU whose rows are left (the attitude then runs on it alone:
  // build_single_imu_model); kNone when neither is.
  enum class ImuLeft { kNone, kA, kB };
  ImuLeft imu_left = ImuLeft::kNone;
  bool enc_a_valid = true;
  bool enc_b_valid = true;
  // The attitude-error states: whether the attitude runs, its C_b_n at this sample and
  // the body rate (rad/s) that was integrated over this interval.
  bool attitude_active = false;
  Mat3 C_b_n = Mat3::Identity();
  Vec3 omega_used = Vec3::Zero();
  // The velocity-error states (GNSS-aided mode): whether they are active, the specific
  // force in n (m/s^2) the velocity integrated over this interval, d omega_en_n / d v as
  // [1 / R_phi, 1 / R_lambda, tan(lat) / R_lambda] (1/m; the last 0 when the vertical
  // transport rate does not use the velocity) and 2 Omega sin(lat) (rad/s).
  bool velocity_active = false;
  Vec3 f_n = Vec3::Zero();
  Vec3 transport = Vec3::Zero();
  double coriolis_u = 0.0;
};

/// What a step reports: the innovations and their variances (for NIS and the grid bank).
struct StepReport {
  int n_meas = 0;                  // scalar measurements used (0..3)
  double nis = 0.0;                // sum of nu^2 / S over the scalar updates
  double log_likelihood = 0.0;     // sum of log N(nu; 0, S)
  double pseudo_innovation = 0.0;  // rad/s
  double pseudo_variance = 0.0;    // (rad/s)^2
};

/// The rows of Phi that differ from I: phiA, phiB, psi_x, psi_y, psi_z, and while the
/// velocity is aided dV_E, dV_N (StepModel::n_dyn of them).
inline constexpr int kDynRows = 5;
inline constexpr std::array<int, kMaxDynRows> kDynIndex = {
    state::kPhiA, state::kPhiB, state::kPsi, state::kPsi + 1, state::kPsi + 2, state::kDV, state::kDV + 1};

/// The pieces of one step that do not depend on the current covariance, shared by the
/// structured step and the dense reference (tests) so both implement the same model.
struct StepModel {
  FilterVec x_lin;                                        // the linearisation point
  int n_dyn = kDynRows;                                   // rows of Phi != I: 5, or 7 aided
  Eigen::Vector2d phi_next;                               // predicted table angles
  Vec3 psi_shift = Vec3::Zero();                          // predicted psi_k - psi_{k-1}
  Eigen::Vector2d dv_next = Eigen::Vector2d::Zero();      // predicted dV_k (aided)
  DynRowsMat A_rows;                                      // rows kDynIndex of Phi (I + dt A)
  Eigen::Matrix<double, kMaxDynRows, kMaxDynRows> Q_dyn;  // process noise on those rows
  FilterRow H_pseudo;                                     // dr_z/dx at phi_mid
  bool pseudo = true;                                     // false: no pseudo-measurement (one IMU)
  double pseudo_residual = 0.0;                           // r_z at the prediction
  double R_pseudo = 0.0;                                  // G(3,:) R_v G(3,:)^T
  Eigen::Matrix<double, kMaxDynRows, 1> S_cross;          // Cov(w, e) on the rows kDynIndex
};

class ErrorFilter {
 public:
  explicit ErrorFilter(const ErrorFilterOptions& options = {});

  /// Start at table angles (rad), error states zero and the Table 1 covariance; the
  /// attitude-error block is zero until start_attitude().
  void reset(double phi_a, double phi_b);
  /// Start from a given state and covariance.
  void reset(const FilterVec& x, const FilterMat& P);
  /// The attitude starts: psi = 0 with covariance P_psi (rad^2, n frame).
  void start_attitude(const Mat3& P_psi);
  /// The caller has removed psi_hat from its attitude: psi <- psi - psi_hat (covariance
  /// unchanged; psi_hat = this filter's psi leaves psi = 0).
  void remove_attitude_error(const Vec3& psi_hat);
  /// A gap in the samples (docs/filter.md, "A gap in the samples"): the attitude error
  /// gains Q_psi (rad^2, n frame) for the time the attitude was not integrated.
  void inflate_attitude(const Mat3& Q_psi);
  /// The filter resumes after dt s it did not see: the table angles are marginalised and
  /// measured anew by the encoders (rad; a non-finite reading leaves its angle with the
  /// held-rate growth), the biases walk theta^2 dt; nothing else is known better or worse
  /// (the other error states are constants). The velocity aiding must have ended.
  void restart_table_angles(double dt, double phi_a, double phi_b);
  /// The velocity aiding starts (MODEL.md §8): dV = 0 with covariance P_dv ((m/s)^2), the
  /// bias b = 0 with sigma accel_bias_sigma0, uncorrelated with the rest.
  void start_velocity(const Eigen::Matrix2d& P_dv);
  /// The velocity aiding ends: dV and b are marginalised out (mean, covariance and
  /// cross-covariances set to zero; the other states' estimates do not change).
  void stop_velocity();
  /// The caller has removed dv_hat from its integrated velocity: dV <- dV - dv_hat.
  void remove_velocity_error(const Eigen::Vector2d& dv_hat);
  /// GNSS velocity measurement z = v_integrated - v_gnss = dV + n (E, N; m/s), n white
  /// with variance R per component: two scalar updates. The report's NIS and likelihood
  /// are those of the two updates (the pseudo-measurement fields stay 0).
  StepReport update_velocity(const Eigen::Vector2d& z, double R);
  /// At most this many rows in one update_scalars().
  static constexpr std::size_t kMaxScalarRows = 3;
  /// Independent scalar measurements z_i = h_i(x) + n_i, n_i ~ N(0, R) independent of
  /// everything else, each given as its row H[i] = dh_i/dx and its innovation z_i - h_i(x0)
  /// at an estimate x0: the update every other one here makes (K = P H^T / S, P -= K S K^T),
  /// one row after the other, with P changed in one pass at the end (the step's queued
  /// form: equal to the updates one after the other to rounding, at the cost of one). Row
  /// i's innovation follows this filter's state as the rows before left it: innovation[i] -
  /// H[i] (x - x0). Only the rows whose bit is set in `rows` are used, and of those only
  /// the ones whose NIS is at most nis_gate. Their NIS and likelihood add to rep; returns
  /// the mask of the rows used.
  std::uint32_t update_scalars(std::span<const FilterRow> H, std::span<const double> innovation, const FilterVec& x0,
                               double R, double nis_gate, std::uint32_t rows, StepReport& rep);

  /// One predict + update step over an interval (structured, allocation-free):
  /// apply(build_step_model(x(), in, options()), in).
  StepReport step(const FilterInput& in);
  /// The step with a model built elsewhere — at this filter's state it is step(); at a
  /// point shared by several filters (a grid bank: the model does not depend on theta)
  /// the predicted means are shifted to this filter's state to first order. The bias
  /// process noise is always this filter's theta. nullptr: the gyro rows are missing.
  StepReport apply(const StepModel* model, const FilterInput& in);

  /// Table-angle rates [phiA_dot, phiB_dot] (rad/s) of the current error estimate for
  /// the readings j at angles (phi_a, phi_b): f = [-r_y, r_x].
  [[nodiscard]] Eigen::Vector2d table_rates(double phi_a, double phi_b, const RateReadings& j) const {
    return table_rates(model_state(), phi_a, phi_b, j, options_);
  }
  /// The corrected body rate (MODEL.md §6) of the current estimate.
  [[nodiscard]] Vec3 body_rate(double phi_a, double phi_b, const RateReadings& j) const {
    return body_rate(model_state(), phi_a, phi_b, j, options_);
  }
  /// The same for an error estimate x (a grid bank's combined estimate).
  static Eigen::Vector2d table_rates(const StateVec& x, double phi_a, double phi_b, const RateReadings& j,
                                     const ErrorFilterOptions& o);
  static Vec3 body_rate(const StateVec& x, double phi_a, double phi_b, const RateReadings& j,
                        const ErrorFilterOptions& o);

  [[nodiscard]] const FilterVec& x() const { return x_; }
  [[nodiscard]] const FilterMat& P() const { return P_; }
  /// The 27 states of MODEL.md §5.
  [[nodiscard]] StateVec model_state() const { return x_.head<state::kN>(); }
  [[nodiscard]] const ErrorFilterOptions& options() const { return options_; }
  void set_theta(double theta) { options_.theta = theta; }

  /// The initial covariance implied by the options (Table 1 sigmas), table angles from
  /// the encoder variance, attitude-error block zero.
  [[nodiscard]] FilterMat initial_covariance() const;
  /// Encoder measurement variance sigma^2 + q^2/12, rad^2.
  [[nodiscard]] double encoder_variance() const;

 private:
  /// The states that can be non-zero in P: all while the velocity is aided, else those
  /// before dV; without the real-rig states (options rig_errors) not those either (the
  /// inactive ones have zero rows and columns and are skipped).
  [[nodiscard]] LiveStates live() const;

  ErrorFilterOptions options_;
  FilterVec x_ = FilterVec::Zero();
  FilterMat P_ = FilterMat::Identity();
  bool velocity_active_ = false;  // start_velocity() .. stop_velocity()
};

/// The per-sample gyro noise variances diag(density^2 / dt), IMU A then B, (rad/s)^2.
Eigen::Matrix<double, 6, 1> gyro_noise_variance(const ErrorFilterOptions& o, double dt);

/// Builds the StepModel at state x for one interval.
StepModel build_step_model(const FilterVec& x, const FilterInput& in, const ErrorFilterOptions& options);

/// The StepModel of an interval with one IMU's gyro rows only (in.imu_left, attitude
/// active): no pseudo-measurement, the table angles held with the held-rate growth (the
/// encoders carry them), and psi driven by the error of the rate from that IMU alone,
/// d psi / dx = -dt C_b_n d omega/dx with single_imu_body_rate_jacobian (docs/filter.md,
/// "A gyro row missing").
StepModel build_single_imu_model(const FilterVec& x, const FilterInput& in, const ErrorFilterOptions& options);

/// Whether apply() takes build_single_imu_model for in (one IMU's rows, the attitude
/// active); with both IMUs' rows it takes build_step_model, else none (nullptr).
bool uses_single_imu_model(const FilterInput& in);

}  // namespace twinspin
