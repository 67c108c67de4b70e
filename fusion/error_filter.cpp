#include "fusion/error_filter.h"

#include <cmath>
#include <numbers>

namespace twinspin {

using namespace state;

namespace {

// Per-sample gyro noise covariance diag(density^2 / dt), IMU A then B (MODEL.md §4: the
// per-sample sigma scales with sqrt(rate) so that the density stays the same).
Eigen::Matrix<double, 6, 1> gyro_noise_variance(const ErrorFilterOptions& o, double dt) {
  Eigen::Matrix<double, 6, 1> r;
  r.head<3>() = o.gyro_noise_density_a.array().square() / dt;
  r.tail<3>() = o.gyro_noise_density_b.array().square() / dt;
  return r;
}

// Table-angle rates f = [-r_y, r_x] (MODEL.md §5, eq. (5)).
Eigen::Vector2d rates_of(const Vec3& r) { return {-r.y(), r.x()}; }

// A variance floor for a table angle whose gyro rows are missing: the angle is then
// held and the encoder alone carries it; (0.5 rad/s * dt)^2 covers the modulation law.
constexpr double kHeldRateSigma = 0.5;  // rad/s

void add_process_noise(StateMat& P, const Eigen::Matrix2d& Q_phi, double q_bias) {
  P.block<2, 2>(kPhiA, kPhiA) += Q_phi;
  for (int i = 0; i < 3; ++i) {
    P(kEpsA + i, kEpsA + i) += q_bias;
    P(kEpsB + i, kEpsB + i) += q_bias;
  }
}

// Scalar update with measurement row h and cross-covariance vector s between the
// prediction error and the measurement noise (zero for independent noise).
template <typename HRow, typename SVec>
double scalar_update(StateVec& x, StateMat& P, const HRow& h, const SVec& s, double innovation, double R,
                     StepReport& rep) {
  const StateVec Pht = P * h.transpose();
  const StateVec c = Pht + s;
  const double S = (h * Pht)(0) + 2.0 * (h * s)(0) + R;
  x.noalias() += c * (innovation / S);
  P.noalias() -= (c / S) * c.transpose();
  rep.n_meas += 1;
  rep.nis += innovation * innovation / S;
  rep.log_likelihood += -0.5 * (std::log(2.0 * std::numbers::pi * S) + innovation * innovation / S);
  return S;
}

// The same for a measurement of one state (encoder), avoiding the dense product.
void state_update(StateVec& x, StateMat& P, int index, double innovation, double R, StepReport& rep) {
  const StateVec c = P.col(index);
  const double S = c(index) + R;
  x.noalias() += c * (innovation / S);
  P.noalias() -= (c / S) * c.transpose();
  rep.n_meas += 1;
  rep.nis += innovation * innovation / S;
  rep.log_likelihood += -0.5 * (std::log(2.0 * std::numbers::pi * S) + innovation * innovation / S);
}

}  // namespace

StepModel build_step_model(const StateVec& x, const FilterInput& in, const ErrorFilterOptions& o) {
  StepModel m;
  const double dt = in.dt;
  const Eigen::Vector2d phi0(x(kPhiA), x(kPhiB));
  const Eigen::Vector2d f0 = rates_of(rate_residual(x, phi0(0), phi0(1), in.gyro, o.delta_column));
  const Eigen::Vector2d phi_mid = phi0 + 0.5 * dt * f0;

  Mat3xN R;
  const Vec3 r = rate_residual_jacobian(x, phi_mid(0), phi_mid(1), in.gyro, o.delta_column, R);
  m.phi_next = phi0 + dt * rates_of(r);
  m.A_rows.row(0) = -dt * R.row(1);
  m.A_rows.row(1) = dt * R.row(0);
  m.A_rows(0, kPhiA) += 1.0;
  m.A_rows(1, kPhiB) += 1.0;

  const Mat3x6 G = noise_rows(phi_mid(0), phi_mid(1));
  Eigen::Matrix<double, 2, 6> Gd;
  Gd.row(0) = -G.row(1);
  Gd.row(1) = G.row(0);
  const Eigen::Matrix<double, 6, 1> Rv = gyro_noise_variance(o, dt);
  m.Q_phi = dt * dt * Gd * Rv.asDiagonal() * Gd.transpose();
  m.q_bias = o.theta * o.theta * dt;
  m.H_pseudo = R.row(2);
  m.pseudo_residual = r.z();
  m.R_pseudo = (G.row(2) * Rv.asDiagonal() * G.row(2).transpose())(0);
  m.S_cross = o.correlated_noise ? Eigen::Vector2d(dt * Gd * Rv.asDiagonal() * G.row(2).transpose())
                                 : Eigen::Vector2d::Zero();
  return m;
}

ErrorFilter::ErrorFilter(const ErrorFilterOptions& options) : options_(options) { reset(0.0, 0.0); }

double ErrorFilter::encoder_variance() const {
  return options_.encoder_sigma * options_.encoder_sigma + options_.encoder_quantum * options_.encoder_quantum / 12.0;
}

StateMat ErrorFilter::initial_covariance() const {
  StateVec var = StateVec::Zero();
  var(kPhiA) = var(kPhiB) = encoder_variance();
  for (int col = 0; col < 3; ++col) {
    for (int row = 0; row < 3; ++row) {
      const double s = row == col ? options_.sigma_scale0 : options_.sigma_misalignment0;
      var(c_index(kCA, row, col)) = s * s;
      var(c_index(kCB, row, col)) = s * s;
    }
  }
  var.segment<3>(kEpsA).setConstant(options_.sigma_bias0 * options_.sigma_bias0);
  var.segment<3>(kEpsB).setConstant(options_.sigma_bias0 * options_.sigma_bias0);
  var(kDelta) = options_.sigma_delta0 * options_.sigma_delta0;
  return var.asDiagonal();
}

void ErrorFilter::reset(double phi_a, double phi_b) {
  x_.setZero();
  x_(kPhiA) = phi_a;
  x_(kPhiB) = phi_b;
  P_ = initial_covariance();
}

void ErrorFilter::reset(const StateVec& x, const StateMat& P) {
  x_ = x;
  P_ = P;
}

Eigen::Vector2d ErrorFilter::table_rates(double phi_a, double phi_b, const RateReadings& j) const {
  return rates_of(rate_residual(x_, phi_a, phi_b, j, options_.delta_column));
}

StepReport ErrorFilter::step(const FilterInput& in) {
  StepReport rep;
  if (in.gyro_valid) {
    const StepModel m = build_step_model(x_, in, options_);
    // Covariance prediction, MODEL.md §5 structure: P^- = Phi P Phi^T + Q with Phi = I
    // except the rows phiA, phiB (= A_rows). N = A_rows P gives those rows; by symmetry
    // their transpose gives the columns, and N A_rows^T the 2x2 corner.
    const Eigen::Matrix<double, 2, kN> N = m.A_rows * P_;
    const Eigen::Matrix2d corner = N * m.A_rows.transpose();
    P_.block<2, kN>(kPhiA, 0) = N;
    P_.block<kN, 2>(0, kPhiA) = N.transpose();
    P_.block<2, 2>(kPhiA, kPhiA) = corner;
    add_process_noise(P_, m.Q_phi, m.q_bias);
    x_(kPhiA) = m.phi_next(0);
    x_(kPhiB) = m.phi_next(1);

    // Pseudo-measurement 0 = r_z + G(3,:) v with the correlated-noise gain. The residual
    // was evaluated at the prior state; to first order the innovation at the predicted
    // state is the same (x~ is not changed by the prediction, phi_mid is the same point).
    StateVec s = StateVec::Zero();
    s.head<2>() = m.S_cross;
    const double nu = -m.pseudo_residual;
    const double S = scalar_update(x_, P_, m.H_pseudo, s, nu, m.R_pseudo, rep);
    rep.pseudo_innovation = nu;
    rep.pseudo_variance = S;
  } else {
    // No gyro rows: hold the error states, let the encoders carry the angles.
    const double q = kHeldRateSigma * in.dt;
    add_process_noise(P_, Eigen::Matrix2d::Identity() * q * q, options_.theta * options_.theta * in.dt);
  }

  const double R_enc = encoder_variance();
  if (in.enc_a_valid) state_update(x_, P_, kPhiA, wrap_pi(in.enc_a - x_(kPhiA)), R_enc, rep);
  if (in.enc_b_valid) state_update(x_, P_, kPhiB, wrap_pi(in.enc_b - x_(kPhiB)), R_enc, rep);
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  return rep;
}

}  // namespace twinspin
