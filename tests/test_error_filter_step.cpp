// The structured EKF step against straightforward dense references (MODEL.md §5):
//  * the dense step: P^- = Phi P Phi^T + Q with the full Phi, then one joint
//    3-dimensional update with the cross-covariance of the correlated noise;
//  * the augmented step: the gyro noise v of the interval made part of the state, so
//    the correlation is explicit and a textbook update without cross terms applies.
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include "fusion/error_filter.h"
#include "fusion/gnss_aiding.h"
#include "tests/support/dense_step.h"

namespace twinspin {
namespace {

using namespace state;

struct Case {
  FilterVec x;
  FilterMat P;
  FilterInput in;
  ErrorFilterOptions options;
};

Case random_case(std::mt19937_64& rng, bool velocity = false) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Case c;
  c.x = FilterVec::Zero();
  c.x(kPhiA) = 1.5 * u(rng);
  c.x(kPhiB) = 1.5 * u(rng);
  for (int i = kErr; i < kNF; ++i) c.x(i) = 0.01 * n(rng);
  // MODEL.md §11 states at their physical scale (G ~ 0.06 deg/s/g, tau ~ ms), so that G f
  // stays the small rate error it is.
  c.x.segment<kNRig>(kGA) *= 1e-2;
  c.x(kTau) *= 0.1;
  FilterMat L = FilterMat::Zero();
  for (int i = 0; i < kNF; ++i)
    for (int j = 0; j <= i; ++j) L(i, j) = (i == j ? 1.0 : 0.3) * n(rng) * 1e-2;
  c.P = L * L.transpose() + FilterMat::Identity() * 1e-6;
  c.in.dt = 0.01;
  for (Vec3* v : {&c.in.gyro.gyro_a, &c.in.gyro.gyro_b, &c.in.gyro.gyro_a_f, &c.in.gyro.gyro_b_f})
    *v = Vec3(0.5 * u(rng), 0.5 * u(rng), 0.5 * u(rng));
  // MODEL.md §11 readings: specific forces ~ g, IMU B's angular acceleration.
  for (Vec3* v : {&c.in.gyro.accel_a_f, &c.in.gyro.accel_b_f}) *v = Vec3(5.0 * u(rng), 5.0 * u(rng), 9.8 + u(rng));
  c.in.gyro.gyro_b_dot_f = Vec3(0.2 * u(rng), 0.2 * u(rng), 0.2 * u(rng));
  c.in.enc_a = c.x(kPhiA) + 0.01 * u(rng);
  c.in.enc_b = c.x(kPhiB) + 0.01 * u(rng);
  c.in.attitude_active = true;
  c.in.C_b_n = C_b_n_from_euler({u(rng) * 3.0, u(rng), u(rng)});
  c.in.omega_used = Vec3(u(rng), u(rng), u(rng)) * 0.3;
  // Per-axis noise, so the correlation between dynamics and pseudo-measurement is not zero.
  c.options.gyro_noise_density_a = Vec3(1.0, 2.0, 3.0) * 1e-3;
  c.options.gyro_noise_density_b = Vec3(3.0, 1.5, 0.7) * 1e-3;
  c.options.theta = 1e-4;
  c.options.rig_errors = true;  // the MODEL.md §11 states (StructuredEqualsDenseWithoutRigErrors: off)
  // The GNSS-aided rows (MODEL.md §8), with couplings scaled up so that they matter at 1e-9.
  // (drawn only then, so that the other cases stay what they were)
  c.in.velocity_active = velocity;
  if (!velocity) return c;
  c.in.f_n = Vec3(2.0 * u(rng), 2.0 * u(rng), 9.8 + u(rng));
  c.in.transport = Vec3(1.0 + u(rng), 1.0 + u(rng), u(rng)) * 1e-2;
  c.in.coriolis_u = 0.1 * u(rng);
  c.options.accel_noise_density = 0.01;
  c.options.residual_accel_bias_density = 0.03;
  return c;
}

double rel_diff(const auto& a, const auto& b) { return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff(); }

TEST(ErrorFilterStep, StructuredEqualsDense) {
  std::mt19937_64 rng(1);
  for (int trial = 0; trial < 50; ++trial) {
    const Case c = random_case(rng, trial % 2 == 1);  // odd trials with the velocity rows
    ErrorFilter f(c.options);
    f.reset(c.x, c.P);
    f.step(c.in);
    FilterVec x;
    FilterMat P;
    testing::dense_step(c.x, c.P, c.in, c.options, x, P);
    EXPECT_LT(rel_diff(f.x(), x), 1e-9) << "trial " << trial;
    EXPECT_LT(rel_diff(f.P(), P), 1e-9) << "trial " << trial;
  }
}

TEST(ErrorFilterStep, OneImuLeftDrivesPsiWithThatImusRateAlone) {
  std::mt19937_64 rng(5);
  for (const bool imu_a : {true, false}) {
    for (int trial = 0; trial < 10; ++trial) {
      // GIVEN an interval with one IMU's gyro rows only (the other's NaN), both
      // accelerometers' readings of one body force, and the rate that was integrated that
      // IMU's own at the estimate (docs/filter.md, "A gyro row missing")
      Case c = random_case(rng, trial % 2 == 1);
      FilterInput& in = c.in;
      in.gyro_valid = false;
      in.imu_left = imu_a ? FilterInput::ImuLeft::kA : FilterInput::ImuLeft::kB;
      in.enc_a_valid = in.enc_b_valid = false;
      const StateVec x = c.x.head<kN>();
      const double phi_a = x(kPhiA), phi_b = x(kPhiB);
      const Vec3 f_b(1.0, -2.0, 9.8);
      in.gyro.accel_a_f = C_b_pA(phi_a) * f_b;
      in.gyro.accel_b_f = C_b_pB(phi_b, x(kDelta)) * f_b;
      in.gyro.gyro_b_dot_f.setZero();
      (imu_a ? in.gyro.gyro_a_f : in.gyro.gyro_b_f) = imu_a ? in.gyro.gyro_a : in.gyro.gyro_b;
      for (Vec3* v :
           imu_a ? std::array{&in.gyro.gyro_b, &in.gyro.gyro_b_f} : std::array{&in.gyro.gyro_a, &in.gyro.gyro_a_f})
        v->setConstant(std::numeric_limits<double>::quiet_NaN());
      const double table_rate = 0.3;
      in.omega_used = single_imu_body_rate(x, phi_a, phi_b, in.gyro, imu_a, table_rate);
      // WHEN its model is built and the filter steps with it
      const StepModel m = build_single_imu_model(c.x, in, c.options);
      ErrorFilter f(c.options);
      f.reset(c.x, c.P);
      const StepReport rep = f.step(in);
      // THEN psi's rows are the derivative of psi_k = psi + dt C_b_n (omega_used - omega(x))
      // with omega that IMU's rate alone (central differences),
      ASSERT_TRUE(m.A_rows.allFinite());
      const double h = 1e-6;
      for (int i = 0; i < kN; ++i) {
        StateVec xp = x, xm = x;
        xp(i) += h;
        xm(i) -= h;
        const Vec3 numeric = -in.dt * in.C_b_n *
                             (single_imu_body_rate(xp, xp(kPhiA), xp(kPhiB), in.gyro, imu_a, table_rate) -
                              single_imu_body_rate(xm, xm(kPhiA), xm(kPhiB), in.gyro, imu_a, table_rate)) /
                             (2.0 * h);
        for (int r = 0; r < 3; ++r) EXPECT_NEAR(m.A_rows(2 + r, i), numeric(r), 1e-9 * in.dt) << names()[i];
      }
      // the other IMU's states do not enter it,
      const std::array<int, 4> other = imu_a ? std::array{kCB, kEpsB, kGB, kTau} : std::array{kCA, kEpsA, kGA, kGA};
      for (const int begin : other) {
        const int len = begin == kTau ? 1 : (begin == kEpsA || begin == kEpsB ? 3 : 9);
        EXPECT_EQ(m.A_rows.block(2, begin, 3, len).cwiseAbs().maxCoeff(), 0.0) << names()[begin];
      }
      // there is no pseudo-measurement, the table angles are held, and the structured step
      // is the dense prediction of that model.
      EXPECT_EQ(rep.n_meas, 0);
      EXPECT_EQ(f.x()(kPhiA), c.x(kPhiA));
      EXPECT_EQ(f.x()(kPhiB), c.x(kPhiB));
      EXPECT_LT(rel_diff(f.P(), testing::dense_prediction(m, c.P, in, c.options)), 1e-9) << "trial " << trial;
      // psi's mean moves only with the velocity rows' transport term (the rate integrated
      // was this IMU's at the estimate)
      if (!in.velocity_active) {
        EXPECT_EQ(f.x().segment<3>(kPsi), c.x.segment<3>(kPsi));
      }
    }
  }
}

TEST(ErrorFilterStep, StructuredEqualsDenseWithoutRigErrors) {
  // The thesis' 27-state model (options rig_errors off): the real-rig states are inactive
  // (zero rows and columns, skipped by the structured step), with and without the velocity
  // rows (the skipped states are then one range or two).
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    Case c = random_case(rng, trial % 2 == 1);
    c.options.rig_errors = false;
    ErrorFilter f(c.options);
    f.reset(c.x, c.P);
    if (trial % 2 == 0) f.stop_velocity();
    const FilterVec x0 = f.x();
    const FilterMat P0 = f.P();
    EXPECT_EQ((P0.block<kNRig, kNF>(kGA, 0).cwiseAbs().maxCoeff()), 0.0);
    EXPECT_EQ((x0.segment<kNRig>(kGA).cwiseAbs().maxCoeff()), 0.0);
    f.step(c.in);
    FilterVec x;
    FilterMat P;
    testing::dense_step(x0, P0, c.in, c.options, x, P);
    EXPECT_LT(rel_diff(f.x(), x), 1e-9) << "trial " << trial;
    EXPECT_LT(rel_diff(f.P(), P), 1e-9) << "trial " << trial;
    EXPECT_EQ((f.P().block<kNRig, kNF>(kGA, 0).cwiseAbs().maxCoeff()), 0.0) << "trial " << trial;
    EXPECT_EQ((f.P().block<kNF, kNRig>(0, kGA).cwiseAbs().maxCoeff()), 0.0) << "trial " << trial;
    EXPECT_EQ((f.x().segment<kNRig>(kGA).cwiseAbs().maxCoeff()), 0.0) << "trial " << trial;
  }
}

TEST(ErrorFilterStep, RigErrorStatesStartAtTheirPrior) {
  // MODEL.md §11 priors: sigma 0.05 deg/s/g per entry of G_A, G_B and 5 ms for tau by
  // default; none without the real-rig states (the default).
  ErrorFilterOptions with;
  with.rig_errors = true;
  const ErrorFilter on(with);
  for (int i = kGA; i < kTau; ++i) EXPECT_DOUBLE_EQ(std::sqrt(on.P()(i, i)), 0.05 * kDeg / 9.80665) << names()[i];
  EXPECT_DOUBLE_EQ(std::sqrt(on.P()(kTau, kTau)), 5e-3);
  ErrorFilterOptions o;
  o.rig_errors = false;
  const ErrorFilter off(o);
  EXPECT_EQ((off.P().block<kNRig, kNF>(kGA, 0).cwiseAbs().maxCoeff()), 0.0);
}

TEST(ErrorFilterStep, CorrelatedNoiseEqualsAugmentedState) {
  // Augment x_k with v (6): x_k = f(x_{k-1}) + Gamma v + w_eps, 0 = h(x_k) + G3 v.
  // Gamma, G3 and R_v are built here from noise_rows() and the densities, independently of
  // the filter's cross-covariance formula.
  constexpr int kA = kNF + 6;
  std::mt19937_64 rng(2);
  for (int trial = 0; trial < 30; ++trial) {
    Case c = random_case(rng);
    c.in.enc_a_valid = c.in.enc_b_valid = false;  // the pseudo-measurement alone
    const StepModel m = build_step_model(c.x, c.in, c.options);

    const double dt = c.in.dt;
    // The same midpoint angles the filter evaluates G at.
    const StateVec x27 = c.x.head<kN>();  // the model's states
    const Eigen::Vector2d phi0(c.x(kPhiA), c.x(kPhiB));
    const Vec3 r0 = rate_residual(x27, phi0(0), phi0(1), c.in.gyro, c.options.delta_column);
    const Eigen::Vector2d mid = phi0 + 0.5 * dt * Eigen::Vector2d(-r0.y(), r0.x());
    Mat3xN R;
    Mat3x6 G;
    rate_residual_jacobian(x27, mid(0), mid(1), c.in.gyro, c.options.delta_column, R, G);
    Mat3xN W;
    Mat3x6 Wv;
    body_rate_jacobian(x27, mid(0), mid(1), c.in.gyro, c.options.rate_source, W, Wv);
    Eigen::Matrix<double, 6, 1> rv;
    rv << c.options.gyro_noise_density_a.array().square() / dt, c.options.gyro_noise_density_b.array().square() / dt;
    Eigen::Matrix<double, kNF, 6> Gamma = Eigen::Matrix<double, kNF, 6>::Zero();
    Gamma.row(kPhiA) = -dt * G.row(1);                  // phiA_dot = ... - G(2,:) v
    Gamma.row(kPhiB) = dt * G.row(0);                   // phiB_dot = ... + G(1,:) v
    Gamma.block<3, 6>(kPsi, 0) = dt * c.in.C_b_n * Wv;  // psi_dot = C_b_n (omega_used - omega_true)

    FilterMat Phi = FilterMat::Identity();
    for (int i = 0; i < kDynRows; ++i) Phi.row(kDynIndex[i]) = m.A_rows.row(i);
    FilterMat Qeps = FilterMat::Zero();
    for (int i = 0; i < 3; ++i)
      Qeps(kEpsA + i, kEpsA + i) = Qeps(kEpsB + i, kEpsB + i) = c.options.theta * c.options.theta * dt;

    Eigen::Matrix<double, kA, kA> Pa = Eigen::Matrix<double, kA, kA>::Zero();
    const Eigen::Matrix<double, 6, 6> Rv = rv.asDiagonal();
    Pa.topLeftCorner<kNF, kNF>() = Phi * c.P * Phi.transpose() + Gamma * Rv * Gamma.transpose() + Qeps;
    Pa.topRightCorner<kNF, 6>() = Gamma * Rv;
    Pa.bottomLeftCorner<6, kNF>() = Rv * Gamma.transpose();
    Pa.bottomRightCorner<6, 6>() = Rv;
    Eigen::Matrix<double, 1, kA> Ha;
    Ha << m.H_pseudo, G.row(2);
    const double s = (Ha * Pa * Ha.transpose())(0);
    const Eigen::Matrix<double, kA, 1> K = Pa * Ha.transpose() / s;
    const double nu = -m.pseudo_residual;
    Eigen::Matrix<double, kA, 1> xa = Eigen::Matrix<double, kA, 1>::Zero();
    xa.head<kNF>() = c.x;
    xa(kPhiA) = m.phi_next(0);
    xa(kPhiB) = m.phi_next(1);
    xa.segment<3>(kPsi) += m.psi_shift;
    xa += K * nu;
    const Eigen::Matrix<double, kA, kA> Pa_post = Pa - K * s * K.transpose();

    ErrorFilter f(c.options);
    f.reset(c.x, c.P);
    f.step(c.in);
    EXPECT_LT(rel_diff(f.x(), FilterVec(xa.head<kNF>())), 1e-9) << "trial " << trial;
    EXPECT_LT(rel_diff(f.P(), FilterMat(Pa_post.topLeftCorner<kNF, kNF>())), 1e-9) << "trial " << trial;

    // The correlation is really there (per-axis noise) and ignoring it changes the result.
    EXPECT_GT(m.S_cross.head<2>().norm(), 1e-3 * std::sqrt(m.Q_dyn.topLeftCorner<2, 2>().trace() * m.R_pseudo));
    ErrorFilterOptions ignore = c.options;
    ignore.correlated_noise = false;
    ErrorFilter g(ignore);
    g.reset(c.x, c.P);
    g.step(c.in);
    EXPECT_GT(rel_diff(g.P(), f.P()), 1e-6);
  }
}

TEST(ErrorFilterStep, VelocityUpdateEqualsDense) {
  // The two scalar GNSS velocity updates against one joint update (MODEL.md §8).
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Case c = random_case(rng, true);
    ErrorFilter f(c.options);
    f.reset(c.x, c.P);
    const Eigen::Vector2d z(0.1 * n(rng), 0.1 * n(rng));
    const StepReport rep = f.update_velocity(z, 0.01);
    FilterVec x = c.x;
    FilterMat P = c.P;
    testing::dense_velocity_update(x, P, z, 0.01);
    EXPECT_LT(rel_diff(f.x(), x), 1e-9) << "trial " << trial;
    EXPECT_LT(rel_diff(f.P(), P), 1e-9) << "trial " << trial;
    // The sequential NIS equals the joint one.
    const Eigen::Vector2d nu = z - c.x.segment<2>(kDV);
    EXPECT_NEAR(rep.nis, velocity_nis(nu, c.P.block<2, 2>(kDV, kDV), 0.01), 1e-9 * rep.nis);
    EXPECT_EQ(rep.n_meas, 2);
  }
}

TEST(ErrorFilterStep, ScalarUpdatesEqualTheJointUpdateAndTheGateDropsARow) {
  // Three scalar rows, one after the other with P changed once at the end, against one
  // joint 3-dimensional update (independent noise: the same posterior).
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  const auto joint = [](const FilterVec& x, const FilterMat& P, const auto& H, const auto& nu, double R,
                        FilterVec& x_out, FilterMat& P_out) {
    const auto S = (H * P * H.transpose() + R * decltype(H * H.transpose())::Identity(H.rows(), H.rows())).eval();
    const auto K = (P * H.transpose() * S.inverse()).eval();
    x_out = x + K * nu;
    P_out = P - K * S * K.transpose();
    return (nu.transpose() * S.inverse() * nu)(0, 0);
  };
  for (int trial = 0; trial < 20; ++trial) {
    Case c = random_case(rng);
    // velocity not active: its rows are not live (ErrorFilter::live())
    c.P.block<kNF - kDV, kNF>(kDV, 0).setZero();
    c.P.block<kNF, kNF - kDV>(0, kDV).setZero();
    c.x.tail<kNF - kDV>().setZero();
    std::array<FilterRow, 3> H{};
    for (FilterRow& h : H)
      for (int k = 0; k < kDV; ++k) h(k) = n(rng);
    const double R = 1e-4;
    std::array<double, 3> nu{};
    for (int i = 0; i < 3; ++i) {
      const double S = H[static_cast<std::size_t>(i)] * c.P * H[static_cast<std::size_t>(i)].transpose() + R;
      nu[static_cast<std::size_t>(i)] = std::sqrt(S) * n(rng);
    }
    Eigen::Matrix<double, 3, kNF> H3;
    for (int i = 0; i < 3; ++i) H3.row(i) = H[static_cast<std::size_t>(i)];
    FilterVec x_ref;
    FilterMat P_ref;
    const double nis_ref = joint(c.x, c.P, H3, Eigen::Vector3d(nu[0], nu[1], nu[2]), R, x_ref, P_ref);
    ErrorFilter f(c.options);
    f.reset(c.x, c.P);
    StepReport rep;
    EXPECT_EQ(f.update_scalars(H, nu, c.x, R, std::numeric_limits<double>::infinity(), 0b111U, rep), 0b111U);
    EXPECT_LT(rel_diff(f.x() - c.x, x_ref - c.x), 1e-8) << "trial " << trial;
    EXPECT_LT(rel_diff(f.P(), P_ref), 1e-8) << "trial " << trial;
    EXPECT_EQ(f.P(), f.P().transpose()) << "exactly symmetric, trial " << trial;
    EXPECT_NEAR(rep.nis, nis_ref, 1e-8 * nis_ref);
    EXPECT_EQ(rep.n_meas, 3);

    // The middle row 1000 sigma off: the gate drops it, the result is the joint update of
    // the other two; so is asking for rows 0 and 2 only.
    std::array<double, 3> far = nu;
    far[1] = 1e3 * std::sqrt(H[1] * c.P * H[1].transpose() + R);
    Eigen::Matrix<double, 2, kNF> H2;
    H2.row(0) = H[0];
    H2.row(1) = H[2];
    joint(c.x, c.P, H2, Eigen::Vector2d(nu[0], nu[2]), R, x_ref, P_ref);
    for (const bool gated : {true, false}) {
      ErrorFilter g(c.options);
      g.reset(c.x, c.P);
      StepReport r2;
      const std::uint32_t used =
          gated ? g.update_scalars(H, far, c.x, R, 10.8, 0b111U, r2)
                : g.update_scalars(H, far, c.x, R, std::numeric_limits<double>::infinity(), 0b101U, r2);
      EXPECT_EQ(used, 0b101U) << "gated " << gated;
      EXPECT_LT(rel_diff(g.x() - c.x, x_ref - c.x), 1e-8) << "trial " << trial << ", gated " << gated;
      EXPECT_LT(rel_diff(g.P(), P_ref), 1e-8) << "trial " << trial << ", gated " << gated;
      EXPECT_EQ(r2.n_meas, 2);
    }
  }
}

TEST(ErrorFilterStep, InactiveVelocityCostsNoRows) {
  // Autonomous: five dynamic rows; aided: seven; stop_velocity() marginalises.
  std::mt19937_64 rng(6);
  Case c = random_case(rng, false);
  EXPECT_EQ(build_step_model(c.x, c.in, c.options).n_dyn, kDynRows);
  c.in.velocity_active = true;
  EXPECT_EQ(build_step_model(c.x, c.in, c.options).n_dyn, kMaxDynRows);
  ErrorFilter f(c.options);
  f.reset(c.x, c.P);
  f.stop_velocity();
  EXPECT_EQ(f.x().segment<2>(kDV), Eigen::Vector2d::Zero());
  EXPECT_EQ((f.P().block<2, kNF>(kDV, 0).cwiseAbs().maxCoeff()), 0.0);
  EXPECT_EQ((f.P().block<kNF, 2>(0, kDV).cwiseAbs().maxCoeff()), 0.0);
  EXPECT_TRUE((f.x().head<kDV>() == c.x.head<kDV>()));
  EXPECT_TRUE((f.P().topLeftCorner<kDV, kDV>() == c.P.topLeftCorner<kDV, kDV>()));
  // and the step on the 30 live states equals the dense step on all 34
  c.in.velocity_active = false;
  const FilterVec x0 = f.x();
  const FilterMat P0 = f.P();
  f.step(c.in);
  FilterVec x;
  FilterMat P;
  testing::dense_step(x0, P0, c.in, c.options, x, P);
  EXPECT_LT(rel_diff(f.x(), x), 1e-9);
  EXPECT_LT(rel_diff(f.P(), P), 1e-9);
  EXPECT_EQ((f.P().block<4, kNF>(kDV, 0).cwiseAbs().maxCoeff()), 0.0);
}

TEST(ErrorFilterStep, EqualNoisePerAxisHasNoCorrelation) {
  // MODEL.md §5: the rows of G are orthogonal per IMU, so equal per-axis noise gives zero
  // cross-covariance even with different noise on the two IMUs.
  std::mt19937_64 rng(4);
  Case c = random_case(rng);
  c.options.gyro_noise_density_a = Vec3::Constant(2e-3);
  c.options.gyro_noise_density_b = Vec3::Constant(5e-3);
  const StepModel m = build_step_model(c.x, c.in, c.options);
  EXPECT_LT(m.S_cross.head<2>().norm(), 1e-18);
}

TEST(ErrorFilterStep, CovarianceStaysSymmetricPositive) {
  std::mt19937_64 rng(9);
  Case c = random_case(rng, true);  // every state active: the velocity rows too
  ErrorFilter f(c.options);
  f.reset(c.x(kPhiA), c.x(kPhiB));
  f.start_velocity(Eigen::Matrix2d::Identity() * 0.01);
  for (int k = 0; k < 2000; ++k) {
    c.in.enc_a = f.x()(kPhiA);
    c.in.enc_b = f.x()(kPhiB);
    f.step(c.in);
  }
  EXPECT_LT((f.P() - f.P().transpose()).cwiseAbs().maxCoeff(), 1e-18);
  const Eigen::LLT<FilterMat> llt(f.P());
  EXPECT_EQ(llt.info(), Eigen::Success);
}

}  // namespace
}  // namespace twinspin

namespace twinspin {
namespace {

TEST(ErrorFilterApply, OwnModelIsStepBitForBit) {
  std::mt19937_64 rng(31);
  for (int trial = 0; trial < 10; ++trial) {
    const Case c = random_case(rng);
    ErrorFilter a(c.options), b(c.options);
    a.reset(c.x, c.P);
    b.reset(c.x, c.P);
    a.step(c.in);
    const StepModel m = build_step_model(c.x, c.in, c.options);
    b.apply(&m, c.in);
    EXPECT_EQ(a.x(), b.x());
    EXPECT_EQ(a.P(), b.P());
  }
}

TEST(ErrorFilterApply, SharedLinearisationShiftsTheMeansToFirstOrder) {
  // A bank may build one model at a shared point x_bar and apply it to filters at x_j:
  // the predicted means then differ from the filter's own step at second order in
  // x_j - x_bar, the covariance at first order; a theta that differs from the builder's is
  // used. (The gain depends on P, so the updates are made negligible here to look at the
  // prediction: no encoders, gyro noise so large that the pseudo-measurement weighs ~0.)
  std::mt19937_64 rng(32);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    Case c = random_case(rng);
    c.in.enc_a_valid = c.in.enc_b_valid = false;
    c.options.gyro_noise_density_a = c.options.gyro_noise_density_b = Vec3::Constant(1e4);
    c.options.correlated_noise = false;  // else the (equally huge) cross term keeps the gain
    // The Jacobian's coefficients come from the F readings; where they equal the data it
    // is the exact derivative of the prediction (else they differ by the reading noise).
    c.in.gyro.gyro_a_f = c.in.gyro.gyro_a;
    c.in.gyro.gyro_b_f = c.in.gyro.gyro_b;
    FilterVec x_bar = c.x;
    for (int i = 0; i < kNF; ++i) x_bar(i) += 1e-6 * n(rng);
    // G in rad/s per m/s^2 meets ~10 m/s^2: the same ~1e-6 rad/s offset of the rates.
    x_bar.segment<kNRig - 1>(kGA) = c.x.segment<kNRig - 1>(kGA) + 0.1 * (x_bar - c.x).segment<kNRig - 1>(kGA);
    ErrorFilterOptions own = c.options;
    own.theta = 3.0 * c.options.theta;
    ErrorFilter a(own), b(own);
    a.reset(c.x, c.P);
    b.reset(c.x, c.P);
    a.step(c.in);
    const StepModel shared = build_step_model(x_bar, c.in, c.options);
    b.apply(&shared, c.in);
    Eigen::Index worst = 0;
    (a.x() - b.x()).cwiseAbs().maxCoeff(&worst);
    // (5e-10: the rows A of Phi are dt df/dx at phi_mid and omit the midpoint rule's
    // dt^2/2 df/dphi df/dx, a first-order term in x - x_bar with a dt^2 coefficient,
    // ~1e-10 here; with dt = 1 ms the difference is below 1e-11. The cases' random draws
    // changed with the filter's 32 states, which took two of them past 1e-10.)
    EXPECT_LT((a.x() - b.x()).cwiseAbs().maxCoeff(), 5e-10) << "trial " << trial << " state " << worst;
    const Eigen::Matrix<double, kN, kN> Pa = a.P().topLeftCorner<kN, kN>(), Pb = b.P().topLeftCorner<kN, kN>();
    EXPECT_LT(rel_diff(Pb, Pa), 1e-4) << "trial " << trial;
    // Without the shift the means would be off at first order.
    EXPECT_GT((shared.phi_next - build_step_model(c.x, c.in, c.options).phi_next).cwiseAbs().maxCoeff(), 1e-8);
  }
}

}  // namespace
}  // namespace twinspin
