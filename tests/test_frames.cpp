// Conventions of MODEL.md §2, platform kinematics of §3 and the WGS-84 model, checked on
// hand-worked cases and random round trips (fixed seeds).
#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "fusion/earth.h"
#include "fusion/frames.h"
#include "fusion/units.h"

namespace twinspin {
namespace {

constexpr double kPi = std::numbers::pi;

double max_abs_diff(const Mat3& a, const Mat3& b) { return (a - b).cwiseAbs().maxCoeff(); }

Euler random_euler(std::mt19937& rng, double max_pitch = 89.0 * kDeg) {
  std::uniform_real_distribution<double> full(-kPi, kPi);
  std::uniform_real_distribution<double> pitch(-max_pitch, max_pitch);
  return Euler{full(rng), pitch(rng), full(rng)};
}

// ---- Euler angles, MODEL.md §2 -------------------------------------------------------

TEST(Frames, Heading90MapsForwardToEast) {
  const Mat3 C_b_n = C_b_n_from_euler({90.0 * kDeg, 0.0, 0.0});
  const Vec3 forward_n = C_b_n * Vec3(0.0, 1.0, 0.0);
  EXPECT_NEAR((forward_n - Vec3(1.0, 0.0, 0.0)).norm(), 0.0, 1e-15);
  // The right axis then points South.
  EXPECT_NEAR((C_b_n * Vec3(1.0, 0.0, 0.0) - Vec3(0.0, -1.0, 0.0)).norm(), 0.0, 1e-15);
}

TEST(Frames, PositivePitchRaisesTheNose) {
  const Mat3 C_b_n = C_b_n_from_euler({0.0, 30.0 * kDeg, 0.0});
  const Vec3 forward_n = C_b_n * Vec3(0.0, 1.0, 0.0);
  EXPECT_NEAR((forward_n - Vec3(0.0, std::cos(30.0 * kDeg), std::sin(30.0 * kDeg))).norm(), 0.0, 1e-15);
}

TEST(Frames, PositiveRollPutsTheRightSideDown) {
  const Mat3 C_b_n = C_b_n_from_euler({0.0, 0.0, 30.0 * kDeg});
  const Vec3 right_n = C_b_n * Vec3(1.0, 0.0, 0.0);
  EXPECT_NEAR(right_n.z(), -std::sin(30.0 * kDeg), 1e-15);
  EXPECT_NEAR(right_n.x(), std::cos(30.0 * kDeg), 1e-15);
  EXPECT_NEAR(right_n.y(), 0.0, 1e-15);
  // Forward is untouched by roll.
  EXPECT_NEAR((C_b_n * Vec3(0.0, 1.0, 0.0) - Vec3(0.0, 1.0, 0.0)).norm(), 0.0, 1e-15);
}

TEST(Frames, ZeroAnglesAreENU) { EXPECT_NEAR(max_abs_diff(C_b_n_from_euler({}), Mat3::Identity()), 0.0, 0.0); }

TEST(Frames, ActiveRotationsAreRightHanded) {
  const double a = 0.3;
  EXPECT_NEAR((R_x(a) * Vec3::UnitY() - Vec3(0.0, std::cos(a), std::sin(a))).norm(), 0.0, 1e-15);
  EXPECT_NEAR((R_y(a) * Vec3::UnitZ() - Vec3(std::sin(a), 0.0, std::cos(a))).norm(), 0.0, 1e-15);
  EXPECT_NEAR((R_z(a) * Vec3::UnitX() - Vec3(std::cos(a), std::sin(a), 0.0)).norm(), 0.0, 1e-15);
  // Same as Eigen's (active, right-handed) angle-axis rotations.
  EXPECT_LT(max_abs_diff(R_x(a), Eigen::AngleAxisd(a, Vec3::UnitX()).toRotationMatrix()), 1e-15);
  EXPECT_LT(max_abs_diff(R_y(a), Eigen::AngleAxisd(a, Vec3::UnitY()).toRotationMatrix()), 1e-15);
  EXPECT_LT(max_abs_diff(R_z(a), Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix()), 1e-15);
}

TEST(Frames, EulerDcmEulerRoundTrip) {
  std::mt19937 rng(20240601);
  for (int i = 0; i < 2000; ++i) {
    const Euler e = random_euler(rng);
    const Mat3 C = C_b_n_from_euler(e);
    const Euler back = euler_from_C_b_n(C);
    EXPECT_NEAR(wrap_pi(back.heading - e.heading), 0.0, 1e-12);
    EXPECT_NEAR(back.pitch - e.pitch, 0.0, 1e-12);
    EXPECT_NEAR(wrap_pi(back.roll - e.roll), 0.0, 1e-12);
    EXPECT_LT(max_abs_diff(C_b_n_from_euler(back), C), 1e-14);
  }
}

TEST(Frames, EulerQuatDcmAgree) {
  std::mt19937 rng(7);
  for (int i = 0; i < 2000; ++i) {
    const Euler e = random_euler(rng, 90.0 * kDeg);
    const Quat q = q_b_n_from_euler(e);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    EXPECT_GE(q.w(), 0.0);
    // q_a_b convention: q_b_n.toRotationMatrix() == C_b_n.
    EXPECT_LT(max_abs_diff(q.toRotationMatrix(), C_b_n_from_euler(e)), 1e-14);
    const Euler back = euler_from_q_b_n(q);
    EXPECT_LT(max_abs_diff(C_b_n_from_euler(back), C_b_n_from_euler(e)), 1e-13);
    // The sign of q and its norm do not matter.
    const Quat q_neg(-2.0 * q.w(), -2.0 * q.x(), -2.0 * q.y(), -2.0 * q.z());
    const Euler back_neg = euler_from_q_b_n(q_neg);
    EXPECT_LT(max_abs_diff(C_b_n_from_euler(back_neg), C_b_n_from_euler(e)), 1e-13);
  }
}

TEST(Frames, NearGimbalLockTheDcmSurvivesTheRoundTrip) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> full(-kPi, kPi);
  for (const double pitch_deg : {89.999, -89.999, 89.9999999, 90.0, -90.0}) {
    for (int i = 0; i < 200; ++i) {
      const Euler e{full(rng), pitch_deg * kDeg, full(rng)};
      const Mat3 C = C_b_n_from_euler(e);
      const Euler back = euler_from_C_b_n(C);
      EXPECT_NEAR(back.pitch, e.pitch, 1e-9) << pitch_deg;
      // Heading and roll are (nearly) inseparable here: compare the DCMs.
      EXPECT_LT(max_abs_diff(C_b_n_from_euler(back), C), 1e-9) << pitch_deg;
      const Euler back_q = euler_from_q_b_n(q_b_n_from_euler(e));
      EXPECT_LT(max_abs_diff(C_b_n_from_euler(back_q), C), 1e-9) << pitch_deg;
      EXPECT_LE(std::abs(back.heading), kPi);
    }
  }
}

TEST(Frames, ExactlyAtGimbalLockRollIsZeroAndHeadingCarriesTheAngle) {
  // Pitch +90: C = R_z(-(psi - gamma)) R_x(90°); pitch -90: C = R_z(-(psi + gamma)) R_x(-90°).
  const Euler up{0.5, kPi / 2.0, 0.2};
  const Euler back_up = euler_from_C_b_n(C_b_n_from_euler(up));
  EXPECT_DOUBLE_EQ(back_up.roll, 0.0);
  EXPECT_NEAR(back_up.heading, 0.3, 1e-12);
  const Euler down{0.5, -kPi / 2.0, 0.2};
  const Euler back_down = euler_from_C_b_n(C_b_n_from_euler(down));
  EXPECT_DOUBLE_EQ(back_down.roll, 0.0);
  EXPECT_NEAR(back_down.heading, 0.7, 1e-12);
}

TEST(Frames, HeadingIsWrappedIntoMinusPiPi) {
  const Euler back = euler_from_C_b_n(C_b_n_from_euler({3.0 * kPi / 2.0, 0.1, -0.2}));
  EXPECT_NEAR(back.heading, -kPi / 2.0, 1e-12);
  const Euler south = euler_from_C_b_n(C_b_n_from_euler({kPi, 0.0, 0.0}));
  EXPECT_NEAR(std::abs(south.heading), kPi, 1e-12);
}

// ---- Rotation vectors ----------------------------------------------------------------

TEST(Frames, RotvecQuatRoundTripRandom) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> angle(0.0, kPi - 1e-6);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 axis = Vec3(u(rng), u(rng), u(rng)).normalized();
    const Vec3 rv = angle(rng) * axis;
    const Quat q = quat_from_rotvec(rv);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    EXPECT_LT((rotvec_from_quat(q) - rv).norm(), 1e-13);
    // Agrees with Eigen's angle-axis (Hamilton, active).
    EXPECT_LT(max_abs_diff(q.toRotationMatrix(), Eigen::AngleAxisd(rv.norm(), axis).toRotationMatrix()), 1e-14);
  }
}

TEST(Frames, RotvecTinyAngles) {
  for (const double a : {0.0, 1e-16, 1e-12, 1e-9, 1e-8, 1.0000001e-8, 1e-7}) {
    const Vec3 rv = a * Vec3(0.6, -0.8, 0.0);
    const Quat q = quat_from_rotvec(rv);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    EXPECT_NEAR(q.w(), std::cos(0.5 * a), 1e-16);
    EXPECT_NEAR(q.x(), 0.6 * std::sin(0.5 * a), 1e-24 + 1e-15 * a);
    const Vec3 back = rotvec_from_quat(q);
    // Relative accuracy, not only absolute: a 1e-12 rad increment must survive.
    EXPECT_LE((back - rv).norm(), 1e-12 * a + 1e-30) << a;
  }
}

TEST(Frames, RotvecNearPi) {
  const Vec3 axis = Vec3(1.0, 2.0, -2.0) / 3.0;
  for (const double a : {kPi - 1e-3, kPi - 1e-9, kPi}) {
    const Vec3 rv = a * axis;
    const Quat q = quat_from_rotvec(rv);
    const Vec3 back = rotvec_from_quat(q);
    EXPECT_NEAR(back.norm(), a, 1e-12);
    // At exactly pi either axis sign is the same rotation.
    EXPECT_LT(max_abs_diff(quat_from_rotvec(back).toRotationMatrix(), q.toRotationMatrix()), 1e-14);
    if (a < kPi) {
      EXPECT_LT((back - rv).norm(), 1e-9) << a;
    }
  }
  // Beyond pi the shorter equivalent rotation comes back.
  const Vec3 rv = (kPi + 0.1) * axis;
  const Vec3 back = rotvec_from_quat(quat_from_rotvec(rv));
  EXPECT_LT((back - (-(kPi - 0.1)) * axis).norm(), 1e-13);
}

TEST(Frames, RotvecOfNegatedQuaternionIsTheSameRotation) {
  const Vec3 rv(0.1, -0.2, 0.3);
  const Quat q = quat_from_rotvec(rv);
  const Quat q_neg(-q.w(), -q.x(), -q.y(), -q.z());
  EXPECT_LT((rotvec_from_quat(q_neg) - rv).norm(), 1e-15);
}

TEST(Frames, SkewIsTheCrossProduct) {
  const Vec3 w(0.3, -1.2, 2.5), v(-0.7, 0.4, 1.1);
  EXPECT_LT((skew(w) * v - w.cross(v)).norm(), 1e-15);
}

TEST(Frames, WrapPiEdgeCases) {
  EXPECT_DOUBLE_EQ(wrap_pi(0.0), 0.0);
  EXPECT_DOUBLE_EQ(wrap_pi(kPi), kPi);   // +pi stays
  EXPECT_DOUBLE_EQ(wrap_pi(-kPi), kPi);  // -pi maps to +pi: the interval is (-pi, pi]
  EXPECT_NEAR(wrap_pi(2.0 * kPi), 0.0, 1e-15);
  EXPECT_NEAR(wrap_pi(-2.0 * kPi), 0.0, 1e-15);
  EXPECT_NEAR(wrap_pi(3.0 * kPi / 2.0), -kPi / 2.0, 1e-15);
  EXPECT_NEAR(wrap_pi(-3.0 * kPi / 2.0), kPi / 2.0, 1e-15);
  EXPECT_NEAR(wrap_pi(kPi + 1e-9), -kPi + 1e-9, 1e-15);
  EXPECT_NEAR(wrap_pi(-kPi - 1e-9), kPi - 1e-9, 1e-15);
  EXPECT_NEAR(wrap_pi(1001.0 * kPi / 2.0), kPi / 2.0, 1e-12);
  EXPECT_NEAR(wrap_pi(-1e6), -1e6 + 159155.0 * 2.0 * kPi, 1e-8);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1e4, 1e4);
  for (int i = 0; i < 1000; ++i) {
    const double a = u(rng);
    const double w = wrap_pi(a);
    EXPECT_GT(w, -kPi);
    EXPECT_LE(w, kPi);
    EXPECT_NEAR(std::sin(w), std::sin(a), 1e-11);
    EXPECT_NEAR(std::cos(w), std::cos(a), 1e-11);
  }
}

// ---- Platform kinematics, MODEL.md §3 ------------------------------------------------

TEST(Frames, PlatformMatricesMatchModelSection3) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (int i = 0; i < 200; ++i) {
    const double a = u(rng), b = u(rng);
    Mat3 pa, pb;
    pa << std::cos(a), 0.0, -std::sin(a), 0.0, 1.0, 0.0, std::sin(a), 0.0, std::cos(a);
    pb << 1.0, 0.0, 0.0, 0.0, std::cos(b), std::sin(b), 0.0, -std::sin(b), std::cos(b);
    EXPECT_LT(max_abs_diff(C_b_pA(a), pa), 1e-15);
    EXPECT_LT(max_abs_diff(C_b_pB_tilde(b), pb), 1e-15);
    // Table A turns about y_b, table B about x_b: those axes are fixed.
    EXPECT_LT((C_b_pA(a) * Vec3::UnitY() - Vec3::UnitY()).norm(), 1e-15);
    EXPECT_LT((C_b_pB_tilde(b) * Vec3::UnitX() - Vec3::UnitX()).norm(), 1e-15);

    const double h = 1e-6;
    const Mat3 num_a = (C_b_pA(a + h) - C_b_pA(a - h)) / (2.0 * h);
    const Mat3 num_b = (C_b_pB_tilde(b + h) - C_b_pB_tilde(b - h)) / (2.0 * h);
    EXPECT_LT(max_abs_diff(dC_b_pA(a), num_a), 1e-9);
    EXPECT_LT(max_abs_diff(dC_b_pB_tilde(b), num_b), 1e-9);
  }
}

TEST(Frames, CDeltaIsOrthogonalAndFirstOrderMatchesModel) {
  for (const double d : {-0.02, -1e-3, 1e-4, 1e-3, 0.0175}) {
    const Mat3 C = C_delta(d);
    EXPECT_LT(max_abs_diff(C * C.transpose(), Mat3::Identity()), 1e-15);
    EXPECT_NEAR(C.determinant(), 1.0, 1e-15);
    Mat3 first_order;
    first_order << 1.0, d, 0.0, -d, 1.0, 0.0, 0.0, 0.0, 1.0;
    // Differs only at second order (1 - cos d ~ d^2/2).
    EXPECT_LT(max_abs_diff(C, first_order), 0.51 * d * d);
    EXPECT_GT(max_abs_diff(C, first_order), 0.49 * d * d);
    // The first-order form is not orthogonal: it scales lengths by sqrt(1 + d^2).
    EXPECT_NEAR((first_order * Vec3::UnitX()).norm(), std::sqrt(1.0 + d * d), 1e-15);
  }
  const double b = 0.7, d = 0.01;
  EXPECT_LT(max_abs_diff(C_b_pB(b, d), C_b_pB_tilde(b) * C_delta(d)), 1e-15);
}

// ---- WGS-84, MODEL.md §2 -------------------------------------------------------------

TEST(Earth, SomiglianaGravityAtEquatorAndPole) {
  EXPECT_NEAR(earth::normal_gravity(0.0, 0.0), 9.7803253359, 1e-10);
  EXPECT_NEAR(earth::normal_gravity(kPi / 2.0, 0.0), 9.8321849378, 1e-9);
  EXPECT_NEAR(earth::normal_gravity(-kPi / 2.0, 0.0), 9.8321849378, 1e-9);
  // Default site (59.94° N): about 9.819 m/s^2.
  EXPECT_NEAR(earth::normal_gravity(59.94 * kDeg, 0.0), 9.8190, 5e-4);
  const Vec3 g = earth::gravity_n(0.3, 100.0);
  EXPECT_EQ(g.x(), 0.0);
  EXPECT_EQ(g.y(), 0.0);
  EXPECT_DOUBLE_EQ(g.z(), -earth::normal_gravity(0.3, 100.0));
}

TEST(Earth, FreeAirGradient) {
  for (const double lat_deg : {0.0, 45.0, 59.94, 90.0}) {
    const double lat = lat_deg * kDeg;
    const double per_m = (earth::normal_gravity(lat, 0.0) - earth::normal_gravity(lat, 1000.0)) / 1000.0;
    EXPECT_NEAR(per_m, 3.086e-6, 0.01e-6) << lat_deg;
  }
}

TEST(Earth, RadiiOfCurvature) {
  const double a = earth::kA, e2 = earth::kE2;
  EXPECT_NEAR(earth::meridian_radius(0.0), a * (1.0 - e2), 1e-6);
  EXPECT_NEAR(earth::meridian_radius(0.0), 6335439.327, 1e-3);
  EXPECT_NEAR(earth::prime_vertical_radius(0.0), a, 1e-6);
  EXPECT_NEAR(earth::meridian_radius(kPi / 2.0), a / std::sqrt(1.0 - e2), 1e-6);
  EXPECT_NEAR(earth::prime_vertical_radius(kPi / 2.0), 6399593.626, 1e-3);
  EXPECT_NEAR(earth::meridian_radius(kPi / 2.0), earth::prime_vertical_radius(kPi / 2.0), 1e-6);
}

TEST(Earth, EarthAndTransportRateInEnu) {
  const double lat = 59.94 * kDeg;
  const Vec3 w = earth::omega_ie_n(lat);
  EXPECT_EQ(w.x(), 0.0);
  EXPECT_NEAR(w.y(), earth::kOmega * std::cos(lat), 1e-20);
  EXPECT_NEAR(w.z(), earth::kOmega * std::sin(lat), 1e-20);
  // Driving North turns the n frame about -East, driving East about North and Up.
  const double h = 50.0;
  const Vec3 north = earth::omega_en_n(lat, h, Vec3(0.0, 10.0, 0.0));
  EXPECT_NEAR(north.x(), -10.0 / (earth::meridian_radius(lat) + h), 1e-20);
  EXPECT_EQ(north.y(), 0.0);
  EXPECT_EQ(north.z(), 0.0);
  const Vec3 east = earth::omega_en_n(lat, h, Vec3(10.0, 0.0, 0.0));
  const double r_n = earth::prime_vertical_radius(lat) + h;
  EXPECT_EQ(east.x(), 0.0);
  EXPECT_NEAR(east.y(), 10.0 / r_n, 1e-20);
  EXPECT_NEAR(east.z(), 10.0 * std::tan(lat) / r_n, 1e-20);
}

}  // namespace
}  // namespace twinspin
