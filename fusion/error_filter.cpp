#include "fusion/error_filter.h"

#include <array>
#include <cassert>
#include <cmath>
#include <numbers>

#include "fusion/covariance_kernels.h"

namespace twinspin {

using namespace state;

Eigen::Matrix<double, 6, 1> gyro_noise_variance(const ErrorFilterOptions& o, double dt) {
  // MODEL.md §4: the per-sample sigma scales with sqrt(rate) so that the density stays the same.
  Eigen::Matrix<double, 6, 1> r;
  r.head<3>() = o.gyro_noise_density_a.array().square() / dt;
  r.tail<3>() = o.gyro_noise_density_b.array().square() / dt;
  return r;
}

namespace {

// Velocity-error process noise per horizontal axis over dt, (m/s)^2 (MODEL.md §8).
double velocity_noise_variance(const ErrorFilterOptions& o, double dt) {
  return (o.accel_noise_density * o.accel_noise_density +
          o.residual_accel_bias_density * o.residual_accel_bias_density) *
         dt;
}

// Table-angle rates f = [-r_y, r_x] (MODEL.md §5, eq. (5)).
Eigen::Vector2d rates_of(const Vec3& r) { return {-r.y(), r.x()}; }

void add_bias_noise(FilterMat& P, double q_bias) {
  for (int i = 0; i < 3; ++i) {
    P(kEpsA + i, kEpsA + i) += q_bias;
    P(kEpsB + i, kEpsB + i) += q_bias;
  }
}

// The random walk of the specific-force bias states (aided mode).
void add_accel_bias_noise(FilterMat& P, const ErrorFilterOptions& o, double dt) {
  const double q = o.accel_bias_random_walk * o.accel_bias_random_walk * dt;
  P(kDA, kDA) += q;
  P(kDA + 1, kDA + 1) += q;
}

void accumulate(StepReport& rep, double innovation, double S) {
  rep.n_meas += 1;
  rep.nis += innovation * innovation / S;
  rep.log_likelihood += -0.5 * (std::log(2.0 * std::numbers::pi * S) + innovation * innovation / S);
}

// The scalar updates of one step, applied to P in one pass at the end. A sequence of
// scalar updates is P_q = P_{q-1} + alpha_q c_q c_q^T (alpha_q = -1/S_q), so every product
// a later update needs from P_{q-1} is P's own plus the queued terms: P_{q-1} h =
// P h + sum alpha_p c_p (c_p . h). The result is that of the updates one after the other
// (to rounding), with one pass over P's lower triangle instead of one per update.
// P must be full (symmetric) when the first update is queued; flush() leaves only the
// lower triangle current, kernels::mirror_lower() copies it to the upper one.
class QueuedUpdates {
 public:
  static constexpr int kMax = static_cast<int>(kernels::kMaxRankUpdate);

  // P_{q-1} h, with P h given.
  void add_queued(const FilterVec& h, FilterVec& Ph) const {
    for (int q = 0; q < n_; ++q) Ph.noalias() += (alpha_[q] * c_[q].dot(h)) * c_[q];
  }
  // Column `index` of P_{q-1}.
  void column(const FilterMat& P, int index, FilterVec& out) const {
    out = P.col(index);
    for (int q = 0; q < n_; ++q) out.noalias() += (alpha_[q] * c_[q](index)) * c_[q];
  }
  void push(const FilterVec& c, double alpha) {
    assert(n_ < kMax);  // a step queues the pseudo-measurement and two encoders at most
    c_[n_] = c;
    alpha_[n_] = alpha;
    ++n_;
  }
  // P <- P + sum alpha_q c_q c_q^T on the lower triangle, column by column (contiguous
  // multiply-adds; Eigen's selfadjoint rankUpdate takes a generic run-time-size path that
  // costs more than the arithmetic at this size).
  void flush(FilterMat& P, const LiveStates& live) {
    if (n_ > 0) kernels::lower_rank_update(P, std::span(c_).first(n_), std::span(alpha_).first(n_), live);
    n_ = 0;
  }

 private:
  std::array<FilterVec, kMax> c_;
  std::array<double, kMax> alpha_{};
  int n_ = 0;
};

// A scalar update's gain vector c = P h^T + s and innovation variance S = h P h^T + 2 h s
// + R, with P the covariance after the queued updates; s is the cross-covariance between
// the prediction error and the measurement noise (nullptr: independent noise, s = 0). P
// must be full on entry.
struct ScalarGain {
  FilterVec c;
  double S = 0.0;
};
ScalarGain scalar_gain(const FilterMat& P, const QueuedUpdates& queue, const FilterRow& h, const FilterVec* s, double R,
                       const LiveStates& live) {
  ScalarGain g;
  kernels::live_product(P, h.transpose(), live, g.c);
  queue.add_queued(h.transpose(), g.c);
  const double hPh = h.dot(g.c);
  if (s == nullptr) {
    g.S = hPh + R;
  } else {
    g.c += *s;
    g.S = hPh + 2.0 * h.dot(*s) + R;
  }
  return g;
}

// The update with that gain: x now, P queued.
void queue_update(FilterVec& x, QueuedUpdates& queue, const ScalarGain& g, double innovation, StepReport& rep) {
  x.noalias() += g.c * (innovation / g.S);
  queue.push(g.c, -1.0 / g.S);
  accumulate(rep, innovation, g.S);
}

// Scalar update with the cross-covariance vector s (scalar_gain); queued. Returns S.
double correlated_update(FilterVec& x, const FilterMat& P, QueuedUpdates& queue, const FilterRow& h, const FilterVec& s,
                         double innovation, double R, StepReport& rep, const LiveStates& live) {
  const ScalarGain g = scalar_gain(P, queue, h, &s, R, live);
  queue_update(x, queue, g, innovation, rep);
  return g.S;
}

// A measurement of one state (encoder): its column of P instead of a product; queued.
void state_update(FilterVec& x, const FilterMat& P, QueuedUpdates& queue, int index, double innovation, double R,
                  StepReport& rep) {
  FilterVec c;
  queue.column(P, index, c);
  const double S = c(index) + R;
  x.noalias() += c * (innovation / S);
  queue.push(c, -1.0 / S);
  accumulate(rep, innovation, S);
}

// The queued updates applied to P's lower triangle, then mirrored: P full again.
void finish_updates(FilterMat& P, QueuedUpdates& queue, const LiveStates& live) {
  queue.flush(P, live);
  kernels::mirror_lower(P, live);
}

// The velocity rows of MODEL.md §8, eq. (7), in this filter's convention (psi: the
// computed C^_b_n = (E + [[psi]]) C_b_n, so f^_n = f_n + psi x f_n), rows 5, 6 of A_rows,
// and the coupling of dV into psi through the transport rate, rows 2..4 (before the
// identity is added):
//   dV_E_dot = psi_N f_U - psi_U f_N + 2 Omega_U dV_N
//   dV_N_dot = psi_U f_E - psi_E f_U - 2 Omega_U dV_E
//   (+ (C_b_n [b; 0])_EN, the residual specific-force bias b along x_b, y_b)
//   psi_dot += -Δω_in = [dV_N / R_phi, -dV_E / R_lambda, -dV_E tan(lat) / R_lambda]
// (the computed n frame turns with the transport rate of the computed velocity, and the
// attitude against it by the opposite rotation). The predicted means follow the same
// linear rows; psi's nonlinear part (psi_shift) gains the transport term.
void add_velocity_rows(const FilterInput& in, const FilterVec& x, StepModel& m) {
  const double dt = in.dt;
  const Vec3& f = in.f_n;
  const Vec3& tr = in.transport;
  Eigen::Matrix<double, 3, 2> psi_dv;
  psi_dv << 0.0, tr.x(), -tr.y(), 0.0, -tr.z(), 0.0;
  m.A_rows.block<3, 2>(2, kDV) += dt * psi_dv;
  m.A_rows(5, kPsi + 1) = dt * f.z();
  m.A_rows(5, kPsi + 2) = -dt * f.y();
  m.A_rows(5, kDV + 1) = dt * in.coriolis_u;
  m.A_rows(6, kPsi) = -dt * f.z();
  m.A_rows(6, kPsi + 2) = dt * f.x();
  m.A_rows(6, kDV) = -dt * in.coriolis_u;
  m.A_rows.block<2, 2>(5, kDA) = dt * in.C_b_n.topLeftCorner<2, 2>();  // Δa^n = C_b_n [b; 0]
  const Eigen::Vector2d dv = x.segment<2>(kDV);
  m.psi_shift += dt * psi_dv * dv;
  m.dv_next = dv + m.A_rows.block<2, kNF>(5, 0) * x;
}

using GammaRows = Eigen::Matrix<double, kMaxDynRows, 6>;

// What both step models end with: the velocity rows while aided, the identity on the
// dynamic rows (Phi = I + dt A), and the process noise Gamma Rv Gamma^T plus the velocity
// noise. Returns the gyro noise variances Rv (MODEL.md §5, the discrete-time noise).
Eigen::Matrix<double, 6, 1> finish_dynamics(const FilterVec& xf, const FilterInput& in, const ErrorFilterOptions& o,
                                            const GammaRows& Gamma, StepModel& m) {
  if (in.velocity_active) add_velocity_rows(in, xf, m);
  for (int i = 0; i < m.n_dyn; ++i) m.A_rows(i, kDynIndex[i]) += 1.0;
  const Eigen::Matrix<double, 6, 1> Rv = gyro_noise_variance(o, in.dt);
  m.Q_dyn = Gamma * Rv.asDiagonal() * Gamma.transpose();
  if (in.velocity_active) {
    const double q_v = velocity_noise_variance(o, in.dt);
    m.Q_dyn(5, 5) += q_v;
    m.Q_dyn(6, 6) += q_v;
  }
  return Rv;
}

}  // namespace

StepModel build_step_model(const FilterVec& xf, const FilterInput& in, const ErrorFilterOptions& o) {
  StepModel m;
  m.x_lin = xf;
  const StateVec x = xf.head<kN>();
  const double dt = in.dt;
  const Eigen::Vector2d phi0(x(kPhiA), x(kPhiB));
  const Eigen::Vector2d f0 = rates_of(rate_residual(x, phi0(0), phi0(1), in.gyro, o.delta_column));
  const Eigen::Vector2d phi_mid = phi0 + 0.5 * dt * f0;

  RateJacobians J;
  rate_model_jacobians(x, phi_mid(0), phi_mid(1), in.gyro, o.delta_column, o.rate_source, in.attitude_active, J);
  const Mat3xN& R = J.dr_dx;
  const Mat3x6& G = J.G;
  const Vec3& r = J.r;
  m.phi_next = phi0 + dt * rates_of(r);

  // Rows of Phi (I + dt A) and of Gamma for phiA, phiB, psi (and dV while aided).
  m.A_rows.setZero();
  m.n_dyn = in.velocity_active ? kMaxDynRows : kDynRows;
  GammaRows Gamma = GammaRows::Zero();
  m.A_rows.block<1, kN>(0, 0) = -dt * R.row(1);
  m.A_rows.block<1, kN>(1, 0) = dt * R.row(0);
  Gamma.row(0) = -dt * G.row(1);
  Gamma.row(1) = dt * G.row(0);
  if (in.attitude_active) {
    m.psi_shift = dt * in.C_b_n * (in.omega_used - J.omega);
    m.A_rows.block<3, kN>(2, 0) = -dt * in.C_b_n * J.dw_dx;
    Gamma.block<3, 6>(2, 0) = dt * in.C_b_n * J.dw_dv;
  }
  const Eigen::Matrix<double, 6, 1> Rv = finish_dynamics(xf, in, o, Gamma, m);
  m.H_pseudo.setZero();
  m.H_pseudo.head<kN>() = R.row(2);
  m.pseudo_residual = r.z();
  m.R_pseudo = (G.row(2) * Rv.asDiagonal() * G.row(2).transpose())(0);
  m.S_cross = Gamma * Rv.asDiagonal() * G.row(2).transpose();
  if (!o.correlated_noise) m.S_cross.setZero();
  return m;
}

StepModel build_single_imu_model(const FilterVec& xf, const FilterInput& in, const ErrorFilterOptions& o) {
  StepModel m;
  m.x_lin = xf;
  m.pseudo = false;
  const StateVec x = xf.head<kN>();
  const double dt = in.dt;
  const bool imu_a = in.imu_left == FilterInput::ImuLeft::kA;
  const double phi_a = x(kPhiA), phi_b = x(kPhiB), delta = x(kDelta);
  // That IMU's readings only (the other's are missing), and its specific force in both
  // frames as TwinEstimator::body_rate gives it to the rate that was integrated. IMU B's
  // tau dJ_B/dt is left out of the coefficients (its rate's derivative is not smoothed here).
  RateReadings j = in.gyro;
  const Vec3& f_left = imu_a ? j.accel_a_f : j.accel_b_f;
  const Vec3 f_b = !f_left.allFinite() ? Vec3::Zero()
                   : imu_a             ? Vec3(C_b_pA(phi_a).transpose() * f_left)
                                       : Vec3(C_b_pB(phi_b, delta).transpose() * f_left);
  (imu_a ? j.gyro_b : j.gyro_a).setZero();
  (imu_a ? j.gyro_b_f : j.gyro_a_f).setZero();
  j.gyro_b_dot_f.setZero();
  j.accel_a_f = C_b_pA(phi_a) * f_b;
  j.accel_b_f = C_b_pB(phi_b, delta) * f_b;
  Mat3xN dw_dx;
  Mat3x6 dw_dv;
  single_imu_body_rate_jacobian(x, phi_a, phi_b, j, imu_a, in.omega_used, dw_dx, dw_dv);

  // Rows of Phi: the angles held (I; their growth in Q), psi as in build_step_model with
  // this IMU's rate. The mean: the rate integrated was this IMU's at the estimate, so psi's
  // own shift is zero (a bank's filters get theirs from A_rows (x - x_lin) in apply()).
  m.n_dyn = in.velocity_active ? kMaxDynRows : kDynRows;
  m.phi_next = Eigen::Vector2d(phi_a, phi_b);
  m.A_rows.setZero();
  m.A_rows.block<3, kN>(2, 0) = -dt * in.C_b_n * dw_dx;
  GammaRows Gamma = GammaRows::Zero();
  Gamma.block<3, 6>(2, 0) = dt * in.C_b_n * dw_dv;
  finish_dynamics(xf, in, o, Gamma, m);
  const double q_held = o.held_rate_sigma * dt;
  m.Q_dyn(0, 0) += q_held * q_held;
  m.Q_dyn(1, 1) += q_held * q_held;
  m.H_pseudo.setZero();
  m.S_cross.setZero();
  return m;
}

bool uses_single_imu_model(const FilterInput& in) {
  return !in.gyro_valid && in.imu_left != FilterInput::ImuLeft::kNone && in.attitude_active;
}

ErrorFilter::ErrorFilter(const ErrorFilterOptions& options) : options_(options) { reset(0.0, 0.0); }

double ErrorFilter::encoder_variance() const {
  return options_.encoder_sigma * options_.encoder_sigma + options_.encoder_quantum * options_.encoder_quantum / 12.0;
}

FilterMat ErrorFilter::initial_covariance() const {
  FilterVec var = FilterVec::Zero();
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
  if (options_.rig_errors) {
    // MODEL.md §11: G_A, G_B per entry and tau.
    var.segment<18>(kGA).setConstant(options_.sigma_g_sensitivity0 * options_.sigma_g_sensitivity0);
    var(kTau) = options_.sigma_time_offset0 * options_.sigma_time_offset0;
  }
  return var.asDiagonal();
}

void ErrorFilter::reset(double phi_a, double phi_b) {
  x_.setZero();
  x_(kPhiA) = phi_a;
  x_(kPhiB) = phi_b;
  P_ = initial_covariance();
  velocity_active_ = false;
}

void ErrorFilter::reset(const FilterVec& x, const FilterMat& P) {
  x_ = x;
  P_ = P;
  velocity_active_ = P.block<4, kNF>(kDV, 0).cwiseAbs().maxCoeff() > 0.0;
  if (!options_.rig_errors) {
    // The thesis' model: the real-rig states stay zero and inactive.
    x_.segment<kNRig>(kGA).setZero();
    P_.block<kNRig, kNF>(kGA, 0).setZero();
    P_.block<kNF, kNRig>(0, kGA).setZero();
  }
}

LiveStates ErrorFilter::live() const {
  // The real-rig states kGA .. kTau, then psi, then dV and b (contiguous).
  const int end = velocity_active_ ? kNF : kDV;
  if (options_.rig_errors) return {{0, 0}, {end, 0}, 1};
  return {{0, kPsi}, {kGA, end}, 2};
}

void ErrorFilter::start_attitude(const Mat3& P_psi) {
  x_.segment<3>(kPsi).setZero();
  P_.block<3, kNF>(kPsi, 0).setZero();
  P_.block<kNF, 3>(0, kPsi).setZero();
  P_.block<3, 3>(kPsi, kPsi) = P_psi;
}

void ErrorFilter::remove_attitude_error(const Vec3& psi_hat) { x_.segment<3>(kPsi) -= psi_hat; }

void ErrorFilter::inflate_attitude(const Mat3& Q_psi) { P_.block<3, 3>(kPsi, kPsi) += Q_psi; }

void ErrorFilter::restart_table_angles(double dt, double phi_a, double phi_b) {
  add_bias_noise(P_, options_.theta * options_.theta * dt);
  const double q = options_.held_rate_sigma * dt;
  const double phi[2] = {phi_a, phi_b};
  for (int i = 0; i < 2; ++i) {
    const int k = kPhiA + i;
    if (!std::isfinite(phi[i])) {
      P_(k, k) += q * q;
      continue;
    }
    // Marginalise the old angle (its row and column go) and measure it with the encoder
    // against a flat prior: mean = reading, variance = the encoder's, uncorrelated.
    P_.row(k).setZero();
    P_.col(k).setZero();
    P_(k, k) = encoder_variance();
    x_(k) = phi[i];
  }
}

void ErrorFilter::start_velocity(const Eigen::Matrix2d& P_dv) {
  stop_velocity();
  P_.block<2, 2>(kDV, kDV) = P_dv;
  P_.block<2, 2>(kDA, kDA) = Eigen::Matrix2d::Identity() * options_.accel_bias_sigma0 * options_.accel_bias_sigma0;
  velocity_active_ = true;
}

void ErrorFilter::stop_velocity() {
  // Marginalisation of a Gaussian: drop the rows and columns, the rest is unchanged.
  x_.segment<4>(kDV).setZero();  // dV and b (contiguous)
  P_.block<4, kNF>(kDV, 0).setZero();
  P_.block<kNF, 4>(0, kDV).setZero();
  velocity_active_ = false;
}

void ErrorFilter::remove_velocity_error(const Eigen::Vector2d& dv_hat) { x_.segment<2>(kDV) -= dv_hat; }

StepReport ErrorFilter::update_velocity(const Eigen::Vector2d& z, double R) {
  // MODEL.md §8: GNSS velocity against the integrated one, H = unit rows at dV.
  StepReport rep;
  QueuedUpdates queue;
  for (int i = 0; i < 2; ++i) state_update(x_, P_, queue, kDV + i, z(i) - x_(kDV + i), R, rep);
  finish_updates(P_, queue, live());
  return rep;
}

std::uint32_t ErrorFilter::update_scalars(std::span<const FilterRow> H, std::span<const double> innovation,
                                          const FilterVec& x0, double R, double nis_gate, std::uint32_t rows,
                                          StepReport& rep) {
  static_assert(kMaxScalarRows <= QueuedUpdates::kMax);
  assert(H.size() <= kMaxScalarRows && innovation.size() == H.size());
  QueuedUpdates queue;
  std::uint32_t used = 0;
  const LiveStates l = live();
  for (std::size_t i = 0; i < H.size(); ++i) {
    if ((rows & (1U << i)) == 0U) continue;
    // The row's innovation where this filter's state is now, gated on P after the rows
    // before (queued).
    const double nu = innovation[i] - H[i].dot(x_ - x0);
    const ScalarGain g = scalar_gain(P_, queue, H[i], nullptr, R, l);
    if (!(nu * nu / g.S <= nis_gate)) continue;
    queue_update(x_, queue, g, nu, rep);
    used |= 1U << i;
  }
  if (used != 0U) finish_updates(P_, queue, l);
  return used;
}

Eigen::Vector2d ErrorFilter::table_rates(const StateVec& x, double phi_a, double phi_b, const RateReadings& j,
                                         const ErrorFilterOptions& o) {
  return rates_of(rate_residual(x, phi_a, phi_b, j, o.delta_column));
}

Vec3 ErrorFilter::body_rate(const StateVec& x, double phi_a, double phi_b, const RateReadings& j,
                            const ErrorFilterOptions& o) {
  return twinspin::body_rate(x, phi_a, phi_b, j, o.rate_source);
}

StepReport ErrorFilter::step(const FilterInput& in) {
  if (in.gyro_valid) {
    const StepModel m = build_step_model(x_, in, options_);
    return apply(&m, in);
  }
  if (uses_single_imu_model(in)) {
    const StepModel m = build_single_imu_model(x_, in, options_);
    return apply(&m, in);
  }
  return apply(nullptr, in);
}

StepReport ErrorFilter::apply(const StepModel* model, const FilterInput& in) {
  StepReport rep;
  QueuedUpdates queue;  // the pseudo-measurement and encoder updates, one pass over P at the end
  if (in.velocity_active) velocity_active_ = true;  // (start_velocity() normally did it)
  if (model != nullptr) {
    const StepModel& m = *model;
    // A model linearised elsewhere (a bank's shared point): first-order shift of the
    // predicted means to this filter's state. dx is exactly zero for its own model.
    const FilterVec dx = x_ - m.x_lin;
    const int n = m.n_dyn;
    const Eigen::Matrix<double, kMaxDynRows, 1> shift = m.A_rows * dx;
    // Covariance prediction P^- = Phi P Phi^T + Q with Phi = I except the rows kDynIndex
    // (= A_rows): N = A_rows P gives those rows, by symmetry their transpose the columns,
    // and N A_rows^T the corner where both meet.
    // Computed as P A_rows^T (P is symmetric) by the register-blocked kernel: at this size
    // Eigen's GEMM spends more on packing its operands than on the arithmetic, and its
    // matrix-vector products read P once per row of A_rows.
    DynColsMat Nt;
    kernels::rows_product(P_, m.A_rows, n, live(), Nt);
    Eigen::Matrix<double, kMaxDynRows, kMaxDynRows> corner;
    const Eigen::Matrix<double, kNF, kMaxDynRows> At = m.A_rows.transpose();  // contiguous rows
    for (int i = 0; i < n; ++i) {
      for (int j = i; j < n; ++j) {  // symmetric: the upper triangle, mirrored
        corner(i, j) = At.col(i).dot(Nt.col(j)) + m.Q_dyn(i, j);
        corner(j, i) = corner(i, j);
      }
    }
    for (int i = 0; i < n; ++i) {
      P_.col(kDynIndex[i]) = Nt.col(i);
      P_.row(kDynIndex[i]) = Nt.col(i).transpose();
    }
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) P_(kDynIndex[i], kDynIndex[j]) = corner(i, j);
    add_bias_noise(P_, options_.theta * options_.theta * in.dt);  // this filter's own theta
    if (n == kMaxDynRows) add_accel_bias_noise(P_, options_, in.dt);
    x_(kPhiA) = m.phi_next(0) + shift(0);
    x_(kPhiB) = m.phi_next(1) + shift(1);
    x_.segment<3>(kPsi) = m.x_lin.segment<3>(kPsi) + m.psi_shift + shift.segment<3>(2);
    if (n == kMaxDynRows) x_.segment<2>(kDV) = m.dv_next + shift.segment<2>(5);

    // Pseudo-measurement 0 = r_z + G(3,:) v with the correlated-noise gain. The residual
    // was evaluated at the prior state; to first order the innovation at the predicted
    // state is the same (x~ is not changed by the prediction, phi_mid is the same point).
    if (m.pseudo) {
      FilterVec s = FilterVec::Zero();
      for (int i = 0; i < n; ++i) s(kDynIndex[i]) = m.S_cross(i);
      const double nu = -(m.pseudo_residual + m.H_pseudo.dot(dx));
      rep.pseudo_variance = correlated_update(x_, P_, queue, m.H_pseudo, s, nu, m.R_pseudo, rep, live());
      rep.pseudo_innovation = nu;
    }
  } else {
    // No gyro rows: hold the error states, let the encoders carry the angles.
    const double q = options_.held_rate_sigma * in.dt;
    P_(kPhiA, kPhiA) += q * q;
    P_(kPhiB, kPhiB) += q * q;
    add_bias_noise(P_, options_.theta * options_.theta * in.dt);
    if (in.velocity_active) {
      // The velocity errors keep their process noise (no attitude coupling without a model).
      const double q_v = velocity_noise_variance(options_, in.dt);
      P_(kDV, kDV) += q_v;
      P_(kDV + 1, kDV + 1) += q_v;
      add_accel_bias_noise(P_, options_, in.dt);
    }
  }

  const double R_enc = encoder_variance();
  if (in.enc_a_valid) state_update(x_, P_, queue, kPhiA, wrap_pi(in.enc_a - x_(kPhiA)), R_enc, rep);
  if (in.enc_b_valid) state_update(x_, P_, queue, kPhiB, wrap_pi(in.enc_b - x_(kPhiB)), R_enc, rep);
  finish_updates(P_, queue, live());
  return rep;
}

}  // namespace twinspin
