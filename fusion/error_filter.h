// The 27-state error filter of MODEL.md §5: an EKF over x = [phiA, phiB, C_A, eps_A, C_B,
// eps_B, delta] driven by the difference of the two IMUs' gyros.
//
// Discrete-time formulation (docs/filter.md gives the derivation), one step per sample
// interval (t_{k-1}, t_k] of length dt:
//
//  * The gyro rows are interval means, so the table-angle equations are integrated over
//    the interval with the rate evaluated at the interval midpoint (explicit midpoint
//    rule): phi_mid = phi_{k-1} + dt/2 f(phi_{k-1}), phi_k = phi_{k-1} + dt f(phi_mid),
//    f = [-r_y, r_x] (see rate_model.h). The error states are constant except the biases,
//    which are Wiener processes: Q_eps = theta^2 dt per axis.
//  * Transition: Phi = I + dt * A with A the two table-angle rows df/dx at phi_mid; all
//    other rows are identity. Process noise on phi: w = dt * Gd v, Gd = [-G(2,:); G(1,:)],
//    v ~ N(0, R_v), R_v = diag(density^2 / dt) per axis and IMU.
//  * Pseudo-measurement of the same interval: 0 = r_z + G(3,:) v, evaluated at phi_mid
//    (the interval's mean rates). Its noise e = G(3,:) v is the same v that drives phi, so
//    Cov(w, e) = s = dt * Gd R_v G(3,:)^T != 0 for per-axis noise. The update uses the
//    exact gain for correlated noise:  c = P^- H^T + s,  S = H P^- H^T + 2 H s + R_e,
//    K = c / S,  P = P^- - c c^T / S  (equivalent to decorrelating the dynamics).
//  * Encoder point samples at t_k: phi_m = phi_k + n, R = sigma_enc^2 + q^2/12,
//    independent of everything else; scalar updates after the pseudo-measurement.
//
// Structure: Phi differs from I only in two rows and Q touches only the phi and bias
// states, so the covariance prediction costs two 27x27 row products instead of a dense
// 27^3 product; the updates are rank-1. No heap allocation per step.
#pragma once

#include "fusion/error_filter_options.h"
#include "fusion/rate_model.h"
#include "fusion/state_layout.h"

namespace twinspin {

/// One interval's input to the filter.
struct FilterInput {
  double dt = 0.0;            // s, t_k - t_{k-1}
  RateReadings gyro;          // raw and F readings of (t_{k-1}, t_k]
  double enc_a = 0.0;         // rad, encoder A at t_k
  double enc_b = 0.0;
  bool gyro_valid = true;     // both IMUs' gyro rows usable
  bool enc_a_valid = true;
  bool enc_b_valid = true;
};

/// What a step reports: the innovations and their variances (for NIS and the grid bank).
struct StepReport {
  int n_meas = 0;                  // scalar measurements used (0..3)
  double nis = 0.0;                // sum of nu^2 / S over the scalar updates
  double log_likelihood = 0.0;     // sum of log N(nu; 0, S)
  double pseudo_innovation = 0.0;  // rad/s
  double pseudo_variance = 0.0;    // (rad/s)^2
};

class ErrorFilter {
 public:
  explicit ErrorFilter(const ErrorFilterOptions& options = {});

  /// Start at table angles (rad), error states zero and the Table 1 covariance.
  void reset(double phi_a, double phi_b);
  /// Start from a given state and covariance.
  void reset(const StateVec& x, const StateMat& P);

  /// One predict + update step over an interval (structured, allocation-free).
  StepReport step(const FilterInput& in);

  /// Table-angle rates [phiA_dot, phiB_dot] (rad/s) of the current error estimate for
  /// the readings j at angles (phi_a, phi_b): f = [-r_y, r_x].
  [[nodiscard]] Eigen::Vector2d table_rates(double phi_a, double phi_b, const RateReadings& j) const;

  [[nodiscard]] const StateVec& x() const { return x_; }
  [[nodiscard]] const StateMat& P() const { return P_; }
  [[nodiscard]] const ErrorFilterOptions& options() const { return options_; }
  void set_theta(double theta) { options_.theta = theta; }

  /// The initial covariance implied by the options (Table 1 sigmas), table angles from
  /// the encoder variance.
  [[nodiscard]] StateMat initial_covariance() const;
  /// Encoder measurement variance sigma^2 + q^2/12, rad^2.
  [[nodiscard]] double encoder_variance() const;

 private:
  ErrorFilterOptions options_;
  StateVec x_ = StateVec::Zero();
  StateMat P_ = StateMat::Identity();
};

/// The pieces of one step that do not depend on the current covariance, shared by the
/// structured step and the dense reference (tests) so both implement the same model.
struct StepModel {
  Eigen::Vector2d phi_next;                          // predicted table angles
  Eigen::Matrix<double, 2, state::kN> A_rows;        // rows phiA, phiB of Phi (already I + dt A)
  Eigen::Matrix2d Q_phi;                             // process noise on the table angles
  double q_bias = 0.0;                               // theta^2 dt on each bias state
  StateRow H_pseudo;                                 // dr_z/dx at phi_mid
  double pseudo_residual = 0.0;                      // r_z at the prediction
  double R_pseudo = 0.0;                             // G(3,:) R_v G(3,:)^T
  Eigen::Vector2d S_cross;                           // Cov(w_phi, e), rows phiA, phiB
};

/// Builds the StepModel at state x for one interval.
StepModel build_step_model(const StateVec& x, const FilterInput& in, const ErrorFilterOptions& options);

}  // namespace twinspin
