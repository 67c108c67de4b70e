// MODEL.md §5: the F and G rows against the truth model of §4, the real-rig columns
// (g-sensitivity, IMU B's time offset) against the truth model of §4 + §11, and the
// Jacobian of the implemented (corrected) model against numerical derivatives.
#include <cstdio>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "fusion/rate_model.h"
#include "fusion/truth_model.h"
#include "fusion/units.h"

namespace twinspin {
namespace {

using namespace state;

struct Motion {
  Vec3 omega_ib_b;
  double phi_a, phi_b, phi_a_dot, phi_b_dot;
};

Motion random_motion(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> angle(-3.0, 3.0), rate(-0.6, 0.6);
  return {Vec3(rate(rng), rate(rng), rate(rng)), angle(rng), angle(rng), rate(rng), rate(rng)};
}

StateVec random_errors(std::mt19937_64& rng, double scale) {
  std::normal_distribution<double> n(0.0, 1.0);
  StateVec x = StateVec::Zero();
  for (int i = kErr; i < kN; ++i) x(i) = scale * n(rng);
  return x;
}

// Readings of the truth model (eq. (1), noise-free) for the errors in x (filter meaning of C).
void truth_readings(const Motion& m, const StateVec& x, Vec3& J_a, Vec3& J_b) {
  const Mat3 C_a = Eigen::Map<const Mat3>(x.data() + kCA);
  const Mat3 C_b = Eigen::Map<const Mat3>(x.data() + kCB);
  J_a = gyro_a_reading(m.omega_ib_b, m.phi_a, m.phi_a_dot, forward_from_filter_C(C_a), x.segment<3>(kEpsA));
  J_b = gyro_b_reading(m.omega_ib_b, m.phi_b, m.phi_b_dot, x(kDelta), forward_from_filter_C(C_b), x.segment<3>(kEpsB));
}

// The measured difference D = C_pA_b J_A - C~_pB_b J_B.
Vec3 difference(const Motion& m, const StateVec& x) {
  Vec3 J_a, J_b;
  truth_readings(m, x, J_a, J_b);
  return C_b_pA(m.phi_a).transpose() * J_a - C_b_pB_tilde(m.phi_b).transpose() * J_b;
}

// The central difference of f(x, phi_a, phi_b) by every state (the angles' columns by the
// angles passed, which the rate model takes instead of x's).
template <class F>
Mat3xN central_difference(const StateVec& x, const Motion& m, double h, F f) {
  Mat3xN d;
  for (int i = 0; i < kN; ++i) {
    StateVec xp = x, xm = x;
    xp(i) += h;
    xm(i) -= h;
    const double pap = i == kPhiA ? m.phi_a + h : m.phi_a, pam = i == kPhiA ? m.phi_a - h : m.phi_a;
    const double pbp = i == kPhiB ? m.phi_b + h : m.phi_b, pbm = i == kPhiB ? m.phi_b - h : m.phi_b;
    d.col(i) = (f(xp, pap, pbp) - f(xm, pam, pbm)) / (2 * h);
  }
  return d;
}

TEST(RateModel, PrintedFRowsMatchCentralDifferenceOfTruthModel) {
  // D = [-phiB_dot, phiA_dot, 0] + F x~ to first order, so dD/dx~ at x~ = 0 is F(1..3,:).
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    const Motion m = random_motion(rng);
    Vec3 J_a, J_b;
    truth_readings(m, StateVec::Zero(), J_a, J_b);
    const auto F = printed_F_rows(m.phi_a, m.phi_b, J_a, J_b);
    const double h = 1e-6;
    for (int i = 0; i < kNErrThesis; ++i) {
      StateVec xp = StateVec::Zero(), xm = StateVec::Zero();
      xp(kErr + i) = h;
      xm(kErr + i) = -h;
      const Vec3 numeric = (difference(m, xp) - difference(m, xm)) / (2.0 * h);
      for (int r = 0; r < 3; ++r) {
        EXPECT_NEAR(F(r, i), numeric(r), 1e-8) << "F(" << r + 1 << "," << i + 1 << ") trial " << trial;
      }
    }
    const Vec3 d0 = difference(m, StateVec::Zero());
    EXPECT_NEAR(d0.x(), -m.phi_b_dot, 1e-12);
    EXPECT_NEAR(d0.y(), m.phi_a_dot, 1e-12);
    EXPECT_NEAR(d0.z(), 0.0, 1e-12);
  }
}

TEST(RateModel, NoiseRowsMatchMODEL) {
  // G(1,:) = [cA 0 sA -1 0 0], G(2,:) = [0 1 0 0 -cB sB], G(3,:) = [-sA 0 cA 0 -sB -cB].
  const double pa = 0.7, pb = -1.1;
  const double cA = std::cos(pa), sA = std::sin(pa), cB = std::cos(pb), sB = std::sin(pb);
  Mat3x6 expected;
  expected << cA, 0, sA, -1, 0, 0, 0, 1, 0, 0, -cB, sB, -sA, 0, cA, 0, -sB, -cB;
  EXPECT_LT((noise_rows(pa, pb) - expected).cwiseAbs().maxCoeff(), 1e-15);
  // And dD/dv of the readings: noise added to J_A, J_B enters D through G.
  std::mt19937_64 rng(5);
  const Motion m{Vec3(0.1, -0.2, 0.3), pa, pb, 0.2, -0.1};
  const Vec3 d0 = difference(m, StateVec::Zero());
  for (int k = 0; k < 6; ++k) {
    Vec3 J_a, J_b;
    truth_readings(m, StateVec::Zero(), J_a, J_b);
    (k < 3 ? J_a(k) : J_b(k - 3)) += 1e-3;
    const Vec3 d = C_b_pA(pa).transpose() * J_a - C_b_pB_tilde(pb).transpose() * J_b;
    EXPECT_LT(((d - d0) / 1e-3 - expected.col(k)).norm(), 1e-12);
  }
}

TEST(RateModel, JacobianAtZeroErrorsEqualsPrintedRows) {
  // The literal model's Jacobian over x~ is F(1..3,:); at zero errors the exact one too.
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Motion m = random_motion(rng);
    RateReadings j;
    truth_readings(m, random_errors(rng, 0.01), j.gyro_a, j.gyro_b);
    j.gyro_a_f = j.gyro_a;
    j.gyro_b_f = j.gyro_b;
    const auto F = printed_F_rows(m.phi_a, m.phi_b, j.gyro_a, j.gyro_b);
    for (DeltaColumn mode : {DeltaColumn::kLiteral, DeltaColumn::kCorrected}) {
      // At x~ = 0 the exact model's Jacobian is the printed F as well (first order).
      Mat3xN R;
      Mat3x6 G;
      rate_residual_jacobian(StateVec::Zero(), m.phi_a, m.phi_b, j, mode, R, G);
      EXPECT_LT((R.block<3, kNErrThesis>(0, kErr) - F).cwiseAbs().maxCoeff(), 1e-14);
      EXPECT_LT((G - noise_rows(m.phi_a, m.phi_b)).cwiseAbs().maxCoeff(), 1e-15);
    }
  }
}

TEST(RateModel, JacobianMatchesCentralDifference) {
  std::mt19937_64 rng(17);
  for (DeltaColumn mode : {DeltaColumn::kLiteral, DeltaColumn::kCorrected}) {
    for (int trial = 0; trial < 20; ++trial) {
      const Motion m = random_motion(rng);
      const StateVec x = random_errors(rng, 0.02);
      RateReadings j;
      truth_readings(m, x, j.gyro_a, j.gyro_b);
      // The literal model is linear in the F readings, so they may differ from the data; the
      // exact model's Jacobian takes its coefficients from the F readings, so it equals the
      // derivative of the residual where they coincide.
      std::normal_distribution<double> n(0.0, mode == DeltaColumn::kLiteral ? 0.01 : 0.0), u(0.0, 1.0);
      j.gyro_a_f = j.gyro_a + Vec3(n(rng), n(rng), n(rng));
      j.gyro_b_f = j.gyro_b + Vec3(n(rng), n(rng), n(rng));
      // MODEL.md §11 readings: specific force ~ g, IMU B's angular acceleration ~ 0.2 rad/s^2.
      j.accel_a_f = 5.0 * Vec3(u(rng), u(rng), u(rng));
      j.accel_b_f = 5.0 * Vec3(u(rng), u(rng), u(rng));
      j.gyro_b_dot_f = 0.2 * Vec3(u(rng), u(rng), u(rng));
      Mat3xN R;
      Mat3x6 G;
      const Vec3 r0 = rate_residual_jacobian(x, m.phi_a, m.phi_b, j, mode, R, G);
      EXPECT_LT((r0 - rate_residual(x, m.phi_a, m.phi_b, j, mode)).norm(), 1e-15);
      const double h = 1e-6;
      const Mat3xN by_state = central_difference(
          x, m, h, [&](const StateVec& xs, double pa, double pb) { return rate_residual(xs, pa, pb, j, mode); });
      for (int i = 0; i < kN; ++i)
        for (int r = 0; r < 3; ++r) EXPECT_NEAR(R(r, i), by_state(r, i), 1e-9) << "dr" << r << "/dx" << i;
      // G = -dr/dv: noise added to the raw readings only.
      for (int k = 0; k < 6; ++k) {
        RateReadings jp = j, jm = j;
        (k < 3 ? jp.gyro_a(k) : jp.gyro_b(k - 3)) += h;
        (k < 3 ? jm.gyro_a(k) : jm.gyro_b(k - 3)) -= h;
        const Vec3 numeric =
            -(rate_residual(x, m.phi_a, m.phi_b, jp, mode) - rate_residual(x, m.phi_a, m.phi_b, jm, mode)) / (2 * h);
        EXPECT_LT((G.col(k) - numeric).norm(), 1e-9) << "G col " << k;
      }
    }
  }
}

TEST(RateModel, SingleImuBodyRateIsTheTrueRateAndItsJacobianTheCentralDifference) {
  std::mt19937_64 rng(29);
  for (const bool imu_a : {true, false}) {
    for (int trial = 0; trial < 10; ++trial) {
      // GIVEN the truth model's readings for random errors (no G, tau) and motion, the other
      // IMU's rows missing (NaN)
      const Motion m = random_motion(rng);
      StateVec x = random_errors(rng, 0.02);
      x.segment<kNRig>(kGA).setZero();
      RateReadings j;
      truth_readings(m, x, j.gyro_a, j.gyro_b);
      (imu_a ? j.gyro_b : j.gyro_a).setConstant(std::numeric_limits<double>::quiet_NaN());
      j.gyro_a_f = j.gyro_a;
      j.gyro_b_f = j.gyro_b;
      std::uniform_real_distribution<double> u(-1.0, 1.0);
      j.accel_a_f = 5.0 * Vec3(u(rng), u(rng), u(rng));
      j.accel_b_f = 5.0 * Vec3(u(rng), u(rng), u(rng));
      const double table_rate = imu_a ? m.phi_a_dot : m.phi_b_dot;
      // WHEN that IMU's rate alone is taken, at the true errors and at errors with G and tau
      const Vec3 w = single_imu_body_rate(x, m.phi_a, m.phi_b, j, imu_a, table_rate);
      // THEN it is the true body rate (MODEL.md §6), its Jacobian the central difference
      EXPECT_LT((w - m.omega_ib_b).norm(), 1e-12);
      x.segment<kNRig>(kGA) = 1e-3 * random_errors(rng, 1.0).segment<kNRig>(kGA);
      const Vec3 w0 = single_imu_body_rate(x, m.phi_a, m.phi_b, j, imu_a, table_rate);
      Mat3xN D;
      Mat3x6 V;
      single_imu_body_rate_jacobian(x, m.phi_a, m.phi_b, j, imu_a, w0, D, V);
      ASSERT_TRUE(D.allFinite() && V.allFinite());
      const double h = 1e-6;
      const Mat3xN by_state = central_difference(x, m, h, [&](const StateVec& xs, double pa, double pb) {
        return single_imu_body_rate(xs, pa, pb, j, imu_a, table_rate);
      });
      for (int i = 0; i < kN; ++i)
        for (int r = 0; r < 3; ++r) EXPECT_NEAR(D(r, i), by_state(r, i), 1e-9) << "dw" << r << "/dx" << i;
      // the noise of that IMU's raw readings only
      for (int k = 0; k < 6; ++k) {
        if ((k < 3) != imu_a) {
          EXPECT_EQ(V.col(k).norm(), 0.0) << "noise col " << k;
          continue;
        }
        RateReadings jp = j, jm = j;
        (k < 3 ? jp.gyro_a(k) : jp.gyro_b(k - 3)) += h;
        (k < 3 ? jm.gyro_a(k) : jm.gyro_b(k - 3)) -= h;
        const Vec3 numeric = (single_imu_body_rate(x, m.phi_a, m.phi_b, jp, imu_a, table_rate) -
                              single_imu_body_rate(x, m.phi_a, m.phi_b, jm, imu_a, table_rate)) /
                             (2 * h);
        EXPECT_LT((V.col(k) - numeric).norm(), 1e-9) << "noise col " << k;
      }
    }
  }
}

// ---- MODEL.md §11: g-sensitivity and IMU B's time offset -------------------------------

// A motion with constant angular accelerations, so that IMU B's reading at t + tau differs
// from the one at t: body rate omega + omega_dot t, table angles phi + phi_dot t +
// phi_ddot t^2 / 2; a constant specific force in body axes.
struct Accelerating {
  Motion m;
  Vec3 omega_dot, f_ib_b;
  double phi_a_ddot, phi_b_ddot;
  [[nodiscard]] Motion at(double t) const {
    return {m.omega_ib_b + omega_dot * t, m.phi_a + m.phi_a_dot * t + 0.5 * phi_a_ddot * t * t,
            m.phi_b + m.phi_b_dot * t + 0.5 * phi_b_ddot * t * t, m.phi_a_dot + phi_a_ddot * t,
            m.phi_b_dot + phi_b_ddot * t};
  }
};

Accelerating random_accelerating(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> acc(-0.3, 0.3), force(-10.0, 10.0);
  return {random_motion(rng), Vec3(acc(rng), acc(rng), acc(rng)), Vec3(force(rng), force(rng), force(rng)), acc(rng),
          acc(rng)};
}

// The readings of §4 + §11 at time 0 (errors of x, filter meaning of C): IMU A at 0 with
// J_A += G_A f_A, IMU B's as stamped at 0 but taken at tau = x(kTau), J_B += G_B f_B; and
// the noise-free F readings the rate model needs (accelerometers, dJ_B/dt at 0).
RateReadings rig_readings(const Accelerating& a, const StateVec& x) {
  // The truth model's G_t = (E - C)^-1 G = M G of the filter's G (fusion/rate_model.h).
  const Mat3 G_a =
      forward_from_filter_C(Eigen::Map<const Mat3>(x.data() + kCA)) * Eigen::Map<const Mat3>(x.data() + kGA);
  const Mat3 G_b =
      forward_from_filter_C(Eigen::Map<const Mat3>(x.data() + kCB)) * Eigen::Map<const Mat3>(x.data() + kGB);
  auto reading_b = [&](double t) {
    const Motion m = a.at(t);
    Vec3 J_a, J_b;
    truth_readings(m, x, J_a, J_b);
    return Vec3(J_b + G_b * accel_b_reading(a.f_ib_b, m.phi_b, x(kDelta), Vec3::Zero()));
  };
  RateReadings j;
  Vec3 unused;
  truth_readings(a.m, x, j.gyro_a, unused);
  j.accel_a_f = accel_a_reading(a.f_ib_b, a.m.phi_a, Vec3::Zero());
  j.accel_b_f = accel_b_reading(a.f_ib_b, a.m.phi_b, x(kDelta), Vec3::Zero());
  j.gyro_a += G_a * j.accel_a_f;
  j.gyro_b = reading_b(x(kTau));
  const double h = 1e-4;
  j.gyro_b_dot_f = (reading_b(h) - reading_b(-h)) / (2.0 * h);
  j.gyro_a_f = j.gyro_a;
  j.gyro_b_f = j.gyro_b;
  return j;
}

Vec3 rig_difference(const Accelerating& a, const StateVec& x) {
  const RateReadings j = rig_readings(a, x);
  return C_b_pA(a.m.phi_a).transpose() * j.gyro_a - C_b_pB_tilde(a.m.phi_b).transpose() * j.gyro_b;
}

TEST(RateModel, RigErrorColumnsMatchCentralDifferenceOfTruthModel) {
  // As the printed rows: D = [-phiB_dot, phiA_dot, 0] + F x~ to first order, so the
  // columns of G_A, G_B and tau of the model's Jacobian at x~ = 0 are dD/dx of the §4 +
  // §11 truth model (readings with J += G f, IMU B taken tau later than its stamp).
  std::mt19937_64 rng(29);
  for (DeltaColumn mode : {DeltaColumn::kLiteral, DeltaColumn::kCorrected}) {
    for (int trial = 0; trial < 30; ++trial) {
      const Accelerating a = random_accelerating(rng);
      const RateReadings j = rig_readings(a, StateVec::Zero());
      Mat3xN R;
      Mat3x6 G;
      rate_residual_jacobian(StateVec::Zero(), a.m.phi_a, a.m.phi_b, j, mode, R, G);
      for (int i = kGA; i < kN; ++i) {
        const double h = i == kTau ? 1e-5 : 1e-6;
        StateVec xp = StateVec::Zero(), xm = StateVec::Zero();
        xp(i) = h;
        xm(i) = -h;
        const Vec3 numeric = (rig_difference(a, xp) - rig_difference(a, xm)) / (2.0 * h);
        for (int r = 0; r < 3; ++r) {
          EXPECT_NEAR(R(r, i), numeric(r), 1e-8 * (1.0 + std::abs(numeric(r))))
              << names()[i] << " row " << r + 1 << " trial " << trial;
        }
      }
    }
  }
}

TEST(RateModel, CorrectedModelRemovesRigErrors) {
  // At the true errors the corrected model's residual gives the table rates: exactly for
  // the g-sensitivity, to first order in tau for the time offset (the rest ~ tau^2 dJ_B^2/dt^2
  // is zero for this motion's linear rates but for the table angles' sin/cos: tau^2 * rate^2).
  std::mt19937_64 rng(31);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Accelerating a = random_accelerating(rng);
    StateVec x = random_errors(rng, 0.01);
    for (int i = kGA; i < kTau; ++i) x(i) = 0.05 * kDpsPerG * n(rng);
    x(kTau) = 0.002 * n(rng);
    const RateReadings j = rig_readings(a, x);
    const Vec3 r = rate_residual(x, a.m.phi_a, a.m.phi_b, j, DeltaColumn::kCorrected);
    const Vec3 err(a.m.phi_b_dot - r.x(), a.m.phi_a_dot + r.y(), r.z());
    EXPECT_LT(err.norm(), 1e-5 * x(kTau) * x(kTau) / 4e-6 + 1e-13) << "trial " << trial;
    // Without the real-rig states the error is what they cause: g-sensitivity x gravity.
    StateVec x27 = x;
    x27.segment<kNRig>(kGA).setZero();
    const Vec3 r27 = rate_residual(x27, a.m.phi_a, a.m.phi_b, j, DeltaColumn::kCorrected);
    EXPECT_GT(Vec3(a.m.phi_b_dot - r27.x(), a.m.phi_a_dot + r27.y(), r27.z()).norm(), 10.0 * err.norm());
  }
}

// Model error of the three rows at the true errors: phiB_dot - r_x, phiA_dot + r_y, r_z.
double model_error(const Motion& m, const StateVec& x, DeltaColumn mode) {
  RateReadings j;
  truth_readings(m, x, j.gyro_a, j.gyro_b);
  j.gyro_a_f = j.gyro_a;
  j.gyro_b_f = j.gyro_b;
  const Vec3 r = rate_residual(x, m.phi_a, m.phi_b, j, mode);
  return Vec3(m.phi_b_dot - r.x(), m.phi_a_dot + r.y(), r.z()).norm();
}

TEST(RateModel, CorrectedModelIsExactLiteralIsNot) {
  // MODEL.md §5 notes: the literal delta column leaves a second-order error
  // (misalignment x table rate x delta); the corrected (exact) model has none at all.
  std::mt19937_64 rng(23);
  double lit = 0.0, cor = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const Motion m = random_motion(rng);
    // Table 1 sized errors: C entries and delta ~1 deg, biases 0.01 deg/s.
    StateVec x = random_errors(rng, 1.0 * 3.14159265 / 180.0);
    x.segment<3>(kEpsA) *= 0.01;
    x.segment<3>(kEpsB) *= 0.01;
    lit += model_error(m, x, DeltaColumn::kLiteral);
    cor += model_error(m, x, DeltaColumn::kCorrected);
  }
  std::printf("model error: literal %.3g rad/s, corrected %.3g rad/s\n", lit / 200, cor / 200);
  EXPECT_GT(lit / 200, 1e-5);
  EXPECT_LT(cor / 200, 1e-14) << "literal " << lit / 200 << " corrected " << cor / 200 << " rad/s";
}

}  // namespace
}  // namespace twinspin
