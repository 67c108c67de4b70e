// Attitude integration of MODEL.md §6 and the single-IMU baseline, in GIVEN / WHEN / THEN
// form. Every motion here has a closed-form truth; rates are fed as exact interval means.
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "fusion/attitude.h"
#include "fusion/earth.h"
#include "fusion/frames.h"
#include "fusion/single_imu_baseline.h"
#include "fusion/units.h"

namespace twinspin {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kLat = 59.94 * kDeg;  // default site, MODEL.md §2
constexpr double kH = 30.0;

using Source = AttitudeOptions::VelocitySource;

AttitudeOptions options(Source source, bool coning = true) {
  AttitudeOptions o;
  o.coning_correction = coning;
  o.velocity_source = source;
  return o;
}

/// Angle of the rotation between two attitudes, rad.
double angle_between(const Quat& a, const Quat& b) { return rotvec_from_quat(a.conjugate() * b).norm(); }

/// Mean over (t0, t1] of R_k(-r t) w0 (body turning about the fixed unit body axis k at
/// rate r, so that a fixed n-frame vector seen in body axes is R_k(-r t) C_n_b(0) w_n).
/// Rodrigues: R(x) = E + sin(x) K + (1 - cos(x)) K^2, integrated in closed form.
Vec3 mean_of_rotating(const Vec3& k, double r, const Vec3& w0, double t0, double t1) {
  const Mat3 K = skew(k);
  const double dt = t1 - t0;
  if (r == 0.0) return w0;
  const double mid = 0.5 * r * (t0 + t1), half = 0.5 * r * dt;
  // (cos(r t1) - cos(r t0)) / (r dt) and (sin(r t1) - sin(r t0)) / (r dt), cancellation-free.
  const double dcos = -2.0 * std::sin(mid) * std::sin(half) / (r * dt);
  const double dsin = 2.0 * std::cos(mid) * std::sin(half) / (r * dt);
  return (Mat3::Identity() + dcos * K + (1.0 - dsin) * K * K) * w0;
}

/// GIVEN a body at attitude q0 turning about body axis k at rate r relative to the n frame
/// (a vehicle at rest at lat, h), WHEN integrated for `steps` intervals of dt, THEN return
/// the angle between the integrated and the true attitude at the end.
double turning_body_error(const Quat& q0, const Vec3& k, double r, double dt, int steps, bool coning = true) {
  AttitudeIntegrator att(options(Source::kNone, coning));
  att.init(q0, kLat, kH);
  const Vec3 w_ie_b0 = q0.conjugate() * earth::omega_ie_n(kLat);
  for (int i = 0; i < steps; ++i) {
    const double t0 = i * dt, t1 = (i + 1) * dt;
    const Vec3 omega_ib_b = r * k + mean_of_rotating(k, r, w_ie_b0, t0, t1);
    att.step(omega_ib_b, Vec3::Zero(), dt);
  }
  const Quat truth = q0 * quat_from_rotvec(k * (r * steps * dt));
  return angle_between(att.q_b_n(), truth);
}

// ---- At rest -----------------------------------------------------------------------

TEST(Attitude, BodyAtRestKeepsItsAttitudeForAnHour) {
  // GIVEN a body at rest on Earth at a non-trivial attitude (so that a wrong composition
  // order of q_n_i and q_b_i would show), gyros reading exactly omega_ib_b = C_n_b omega_ie_n
  const Euler e0{35.0 * kDeg, 12.0 * kDeg, -7.0 * kDeg};
  const Quat q0 = q_b_n_from_euler(e0);
  const Vec3 omega_ib_b = q0.conjugate() * earth::omega_ie_n(kLat);
  AttitudeIntegrator att(options(Source::kNone));
  att.init(q0, kLat, kH);
  // WHEN integrated for 3600 s at 100 Hz
  for (int i = 0; i < 360000; ++i) att.step(omega_ib_b, Vec3::Zero(), 0.01);
  // THEN the attitude is kept to 1e-6 rad
  EXPECT_LT(angle_between(att.q_b_n(), q0), 1e-6);
  const Euler e = att.euler();
  EXPECT_NEAR(wrap_pi(e.heading - e0.heading), 0.0, 1e-6);
  EXPECT_NEAR(e.pitch, e0.pitch, 1e-6);
  EXPECT_NEAR(e.roll, e0.roll, 1e-6);
  EXPECT_EQ(att.v_n(), Vec3::Zero());
  EXPECT_EQ(att.lat(), kLat);
}

TEST(Attitude, GyroReadingWithoutEarthRateDriftsAtEarthRate) {
  // GIVEN a level body at rest whose gyros read zero (Earth rate missing)
  AttitudeIntegrator att(options(Source::kNone));
  att.init(Quat::Identity(), kLat, kH);
  // WHEN integrated for 1000 s
  for (int i = 0; i < 1000; ++i) att.step(Vec3::Zero(), Vec3::Zero(), 1.0);
  // THEN the body has stayed fixed in inertial space while the n frame turned by
  // omega_ie_n t: q_b_n = exp(-omega_ie_n t); to first order the heading grows at
  // Omega sin(lat) (the n frame turns left under an inertially fixed body)
  const Vec3 w = earth::omega_ie_n(kLat);
  EXPECT_LT(angle_between(att.q_b_n(), quat_from_rotvec(-w * 1000.0)), 1e-12);
  EXPECT_NEAR(att.euler().heading, earth::kOmega * std::sin(kLat) * 1000.0, 1e-4);
  EXPECT_GT(att.euler().heading, 0.0);
}

// ---- Constant rates ------------------------------------------------------------------

TEST(Attitude, PositiveRateAboutUpDecreasesHeading) {
  // GIVEN a level body heading 0 turning at +10 °/s about z_b (Up), Earth rate included
  const double r = 10.0 * kDeg;
  AttitudeIntegrator att(options(Source::kNone));
  att.init(Quat::Identity(), kLat, kH);
  const Vec3 w_ie_b0 = earth::omega_ie_n(kLat);
  const double dt = 0.01;
  for (int i = 0; i < 3600; ++i) {
    const double t0 = i * dt, t1 = (i + 1) * dt;
    att.step(r * Vec3::UnitZ() + mean_of_rotating(Vec3::UnitZ(), r, w_ie_b0, t0, t1), Vec3::Zero(), dt);
    const int n = i + 1;
    // WHEN 9, 18, 27 and 36 s have passed THEN the heading is -90°, 180°, +90°, 0°
    if (n == 900) {
      EXPECT_NEAR(att.euler().heading, -kPi / 2.0, 1e-9);
    }
    if (n == 1800) {
      EXPECT_NEAR(std::abs(att.euler().heading), kPi, 1e-9);
    }
    if (n == 2700) {
      EXPECT_NEAR(att.euler().heading, kPi / 2.0, 1e-9);
    }
    if (n % 100 == 0) {
      const Euler e = att.euler();
      EXPECT_NEAR(wrap_pi(e.heading + r * n * dt), 0.0, 1e-9) << n;
      EXPECT_NEAR(e.pitch, 0.0, 1e-9);
      EXPECT_NEAR(e.roll, 0.0, 1e-9);
    }
  }
  EXPECT_NEAR(att.euler().heading, 0.0, 1e-9);
}

TEST(Attitude, ConstantRateAboutABodyAxisAtAGeneralAttitude) {
  // GIVEN random attitudes and random body axes, 20 °/s relative to the n frame
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    const Euler e0{kPi * u(rng), 0.5 * kPi * 0.9 * u(rng), kPi * u(rng)};
    const Vec3 k = Vec3(u(rng), u(rng), u(rng)).normalized();
    // WHEN integrated for 30 s at 100 Hz THEN body turn composes on the right of q_b_n
    EXPECT_LT(turning_body_error(q_b_n_from_euler(e0), k, 20.0 * kDeg, 0.01, 3000), 1e-9);
  }
}

TEST(Attitude, PitchRateRaisesTheNose) {
  // GIVEN a level body heading East, turning at +5 °/s about x_b (Right)
  const Quat q0 = q_b_n_from_euler({kPi / 2.0, 0.0, 0.0});
  AttitudeIntegrator att(options(Source::kNone));
  att.init(q0, kLat, kH);
  const Vec3 w_ie_b0 = q0.conjugate() * earth::omega_ie_n(kLat);
  const double r = 5.0 * kDeg, dt = 0.01;
  for (int i = 0; i < 400; ++i) {
    att.step(r * Vec3::UnitX() + mean_of_rotating(Vec3::UnitX(), r, w_ie_b0, i * dt, (i + 1) * dt), Vec3::Zero(), dt);
  }
  // WHEN 4 s have passed THEN pitch is +20°, heading still East
  const Euler e = att.euler();
  EXPECT_NEAR(e.pitch, 20.0 * kDeg, 1e-9);
  EXPECT_NEAR(e.heading, kPi / 2.0, 1e-9);
  EXPECT_NEAR(e.roll, 0.0, 1e-9);
}

// ---- Coning --------------------------------------------------------------------------

/// Classical coning: q_b_i(t) = q_z(Omega t) ⊗ q_x(a) ⊗ q_z(-Omega t), a rotation by the
/// half-cone angle a about an axis in the x-y plane turning at Omega. Its body rate is
///   omega_ib_b(t) = Omega [-sin a sin(Omega t), sin a cos(Omega t), -(1 - cos a)],
/// whose interval integral is closed-form. Returns the final attitude error, rad.
double coning_error(bool coning_correction, double a, double Omega, double dt, int steps) {
  const auto truth_b_i = [&](double t) {
    return Quat(Eigen::AngleAxisd(Omega * t, Vec3::UnitZ())) * Quat(Eigen::AngleAxisd(a, Vec3::UnitX())) *
           Quat(Eigen::AngleAxisd(-Omega * t, Vec3::UnitZ()));
  };
  AttitudeIntegrator att(options(Source::kNone, coning_correction));
  att.init(truth_b_i(0.0), kLat, kH);  // inertial frame = n frame at t = 0
  for (int i = 0; i < steps; ++i) {
    const double t0 = i * dt, t1 = (i + 1) * dt;
    const Vec3 dtheta(std::sin(a) * (std::cos(Omega * t1) - std::cos(Omega * t0)),
                      std::sin(a) * (std::sin(Omega * t1) - std::sin(Omega * t0)), -Omega * (1.0 - std::cos(a)) * dt);
    att.step(dtheta / dt, Vec3::Zero(), dt);
  }
  const double t = steps * dt;
  // The n frame turned at omega_ie_n about a fixed axis (no velocity): q_n_i = exp(w t).
  const Quat q_n_i = quat_from_rotvec(earth::omega_ie_n(kLat) * t);
  const Quat truth_b_n = q_n_i.conjugate() * truth_b_i(t);
  return angle_between(att.q_b_n(), truth_b_n);
}

TEST(Attitude, ConingCorrectionReducesConingDrift) {
  // GIVEN a coning motion, half-cone 2°, 2 Hz, sampled at 100 Hz for 60 s
  const double a = 2.0 * kDeg, Omega = 2.0 * kPi * 2.0, dt = 0.01;
  const int steps = 6000;
  // WHEN integrated with and without the two-sample coning correction
  const double err_plain = coning_error(false, a, Omega, dt, steps);
  const double err_coning = coning_error(true, a, Omega, dt, steps);
  // THEN the uncorrected drift is the classical one and the correction cuts it by far
  //   (uncorrected: ~ Omega (1 - cos a) (1 - sin(Omega dt)/(Omega dt)) per second)
  const double x = Omega * dt;
  const double drift_theory = Omega * (1.0 - std::cos(a)) * (1.0 - std::sin(x) / x) * steps * dt;
  EXPECT_NEAR(err_plain, drift_theory, 0.02 * drift_theory);  // ~1.2e-3 rad
  EXPECT_LT(err_coning, err_plain / 50.0);                    // ~4e-6 rad (factor ~300)
  RecordProperty("err_plain_rad", std::to_string(err_plain));
  RecordProperty("err_coning_rad", std::to_string(err_coning));
}

TEST(Attitude, ConingErrorShrinksWithTheSampleInterval) {
  // GIVEN the same coning motion WHEN the interval halves THEN the corrected error falls
  // by well over 4 (the two-sample algorithm's drift is O(dt^4) in Omega dt)
  const double a = 2.0 * kDeg, Omega = 2.0 * kPi * 2.0;
  const double e100 = coning_error(true, a, Omega, 0.01, 2000);
  const double e200 = coning_error(true, a, Omega, 0.005, 4000);
  EXPECT_LT(e200, e100 / 8.0);
}

// ---- Levelling -----------------------------------------------------------------------

TEST(Attitude, LevelFromAccelerometersRecoversPitchAndRoll) {
  // GIVEN random attitudes and the exact specific force at rest, f = C_n_b [0, 0, g]
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> full(-kPi, kPi);
  std::uniform_real_distribution<double> pitch(-89.0 * kDeg, 89.0 * kDeg);
  const double g = earth::normal_gravity(kLat, kH);
  for (int i = 0; i < 2000; ++i) {
    const Euler e{full(rng), pitch(rng), full(rng)};
    const Mat3 C_b_n = C_b_n_from_euler(e);
    const Vec3 f = C_b_n.transpose() * (-earth::gravity_n(kLat, kH));
    // WHEN levelled with the true heading
    const Euler lev = level_from_accelerometers(f, e.heading);
    // THEN pitch, roll and the whole DCM come back
    EXPECT_NEAR(lev.pitch, e.pitch, 1e-12);
    EXPECT_NEAR(wrap_pi(lev.roll - e.roll), 0.0, 1e-12);
    EXPECT_NEAR(wrap_pi(lev.heading - e.heading), 0.0, 1e-15);
    EXPECT_LT((C_b_n_from_euler(lev) - C_b_n).cwiseAbs().maxCoeff(), 1e-12);
    // and the scale of f does not matter
    const Euler lev2 = level_from_accelerometers(0.5 * f / g, e.heading);
    EXPECT_NEAR(lev2.pitch, e.pitch, 1e-12);
  }
  // Hand-worked: nose up 30° sees gravity's reaction partly along y_b.
  const Euler up = level_from_accelerometers(Vec3(0.0, 0.5, std::sqrt(3.0) / 2.0), 0.0);
  EXPECT_NEAR(up.pitch, 30.0 * kDeg, 1e-15);
  EXPECT_NEAR(up.roll, 0.0, 1e-15);
  // Right side down 30°: the reaction has a negative x_b component.
  const Euler right_down = level_from_accelerometers(Vec3(-0.5, 0.0, std::sqrt(3.0) / 2.0), 0.0);
  EXPECT_NEAR(right_down.roll, 30.0 * kDeg, 1e-15);
}

// ---- Velocity channels ---------------------------------------------------------------

TEST(Attitude, AccelerometerVelocityAtRestStaysZero) {
  // GIVEN a body at rest at a general attitude with exact gyro and accelerometer readings
  const Quat q0 = q_b_n_from_euler({-120.0 * kDeg, 8.0 * kDeg, 25.0 * kDeg});
  const Vec3 omega_ib_b = q0.conjugate() * earth::omega_ie_n(kLat);
  const Vec3 f_ib_b = q0.conjugate() * (-earth::gravity_n(kLat, kH));
  AttitudeIntegrator att(options(Source::kAccelerometers));
  att.init(q0, kLat, kH);
  // WHEN integrated for 100 s at 100 Hz
  for (int i = 0; i < 10000; ++i) att.step(omega_ib_b, f_ib_b, 0.01);
  // THEN velocity stays ~0, position and attitude are kept
  EXPECT_LT(att.v_n().norm(), 1e-6);
  EXPECT_NEAR(att.lat(), kLat, 1e-12);
  EXPECT_NEAR(att.lon(), 0.0, 1e-12);
  EXPECT_EQ(att.h(), kH);
  EXPECT_LT(angle_between(att.q_b_n(), q0), 1e-9);
}

TEST(Attitude, AccelerometerVelocityCoriolisSign) {
  // GIVEN a level vehicle heading East at a constant 20 m/s along the parallel, with the
  // exact specific force f_n = -g_n + (2 omega_ie_n + omega_en_n) x v_n and body rate
  // omega_ib_b = C_n_b (omega_ie_n + omega_en_n)
  const Vec3 v(20.0, 0.0, 0.0);
  const Quat q0 = q_b_n_from_euler({kPi / 2.0, 0.0, 0.0});
  const Vec3 w_ie = earth::omega_ie_n(kLat), w_en = earth::omega_en_n(kLat, kH, v);
  const Vec3 f_n = -earth::gravity_n(kLat, kH) + (2.0 * w_ie + w_en).cross(v);
  ASSERT_GT(std::abs(f_n.y()), 1e-3);  // the Coriolis term is not negligible
  AttitudeOptions with_vertical = options(Source::kAccelerometers);
  with_vertical.vertical_transport_from_accelerometers = true;  // the full transport rate
  AttitudeIntegrator att(with_vertical);
  att.init(q0, kLat, kH, v);
  AttitudeIntegrator att_default(options(Source::kAccelerometers));
  att_default.init(q0, kLat, kH, v);
  // WHEN integrated for 100 s at 100 Hz
  for (int i = 0; i < 10000; ++i) {
    att.step(q0.conjugate() * (w_ie + w_en), q0.conjugate() * f_n, 0.01);
    att_default.step(q0.conjugate() * (w_ie + w_en), q0.conjugate() * f_n, 0.01);
  }
  // THEN velocity, latitude and attitude are kept, longitude grows at v / (R_N + h) / cos(lat)
  EXPECT_LT((att.v_n() - v).norm(), 1e-6);
  EXPECT_NEAR(att.lat(), kLat, 1e-12);
  EXPECT_NEAR(att.lon(), 20.0 * 100.0 / ((earth::prime_vertical_radius(kLat) + kH) * std::cos(kLat)), 1e-12);
  EXPECT_LT(angle_between(att.q_b_n(), q0), 1e-9);
  // and by default the vertical transport rate v_E tan(lat) / R is left out: the heading
  // then drifts by exactly that rate times 100 s.
  const double expected = w_en.z() * 100.0;
  EXPECT_NEAR(angle_between(att_default.q_b_n(), q0), expected, 1e-3 * expected);
}

TEST(Attitude, AccelerometerVelocityIntegratesAccelerationAndCoriolis) {
  // GIVEN a level vehicle at heading 0 (forward = North) accelerating from rest at
  // 0.1 m/s^2 along y_b for 10 s, the specific force without the Coriolis term, and gyros
  // that see Earth rate and transport rate along the true track v_N(t) = 0.1 t
  const double a = 0.1, dt = 0.01;
  AttitudeIntegrator att(options(Source::kAccelerometers));
  att.init(Quat::Identity(), kLat, kH);
  const Vec3 f = -earth::gravity_n(kLat, kH) + Vec3(0.0, a, 0.0);
  const double r_phi = earth::meridian_radius(kLat) + kH;
  for (int i = 0; i < 1000; ++i) {
    const double t_mid = (i + 0.5) * dt;
    const Vec3 v_mid(0.0, a * t_mid, 0.0);
    const double lat_mid = kLat + 0.5 * a * t_mid * t_mid / r_phi;
    att.step(earth::omega_ie_n(lat_mid) + earth::omega_en_n(lat_mid, kH, v_mid), f, dt);
  }
  // WHEN 10 s have passed THEN v_N = 1 m/s, v_U = 0, latitude moved north by 5 m, and the
  // Coriolis force deflected the vehicle to the right (East, northern hemisphere):
  //   v_E = 2 Omega sin(lat) * integral of v_N dt = 2 Omega sin(lat) * 5 m
  EXPECT_NEAR(att.v_n().y(), 1.0, 1e-6);
  EXPECT_NEAR(att.v_n().x(), 2.0 * earth::kOmega * std::sin(kLat) * 5.0, 1e-6);
  EXPECT_GT(att.v_n().x(), 6e-4);
  EXPECT_EQ(att.v_n().z(), 0.0);
  EXPECT_EQ(att.h(), kH);
  EXPECT_NEAR((att.lat() - kLat) * r_phi, 5.0, 1e-5);
  EXPECT_LT(angle_between(att.q_b_n(), Quat::Identity()), 1e-9);
}

TEST(Attitude, ExternalVelocityTransportRateKeepsALevelVehicleLevel) {
  // GIVEN a level vehicle driving North at 50 m/s for 600 s with external velocity; the
  // true latitude obeys dlat/dt = v_N / (R_phi(lat) + h) (RK4 in the test), the gyros
  // read omega_ib_b = C_n_b (omega_ie_n(lat) + omega_en_n) at mid-interval
  const double vn = 50.0, dt = 0.01;
  const Vec3 v(0.0, vn, 0.0);
  const Quat q0 = q_b_n_from_euler({0.0, 0.0, 0.0});
  AttitudeIntegrator att(options(Source::kExternal));
  att.init(q0, kLat, kH, v);
  const auto lat_rate = [&](double lat) { return vn / (earth::meridian_radius(lat) + kH); };
  double lat_true = kLat;
  for (int i = 0; i < 60000; ++i) {
    const double k1 = lat_rate(lat_true), k2 = lat_rate(lat_true + 0.5 * dt * k1);
    const double k3 = lat_rate(lat_true + 0.5 * dt * k2), k4 = lat_rate(lat_true + dt * k3);
    const double lat_next = lat_true + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    const double lat_mid = 0.5 * (lat_true + lat_next);
    const Vec3 w_in = earth::omega_ie_n(lat_mid) + earth::omega_en_n(lat_mid, kH, v);
    att.step(q0.conjugate() * w_in, Vec3::Zero(), dt);
    lat_true = lat_next;
  }
  // THEN the attitude against the (moving) n frame is kept and the latitude follows
  EXPECT_NEAR(att.lat(), lat_true, 1e-10);
  EXPECT_GT(att.lat() - kLat, 4e-3);
  EXPECT_LT(angle_between(att.q_b_n(), q0), 1e-6);
  // WHEN (negative control) the transport rate is left out of the gyro readings, THEN
  // the computed attitude tilts by about v t / R
  AttitudeIntegrator bad(options(Source::kExternal));
  bad.init(q0, kLat, kH, v);
  for (int i = 0; i < 60000; ++i) bad.step(q0.conjugate() * earth::omega_ie_n(kLat), Vec3::Zero(), dt);
  EXPECT_GT(angle_between(bad.q_b_n(), q0), 1e-3);
}

TEST(Attitude, VelocitySourceNoneIgnoresVelocity) {
  AttitudeIntegrator att(options(Source::kNone));
  att.init(Quat::Identity(), kLat, kH, Vec3(10.0, 10.0, 1.0));
  EXPECT_EQ(att.v_n(), Vec3::Zero());
  att.set_velocity(Vec3(5.0, 0.0, 0.0));
  EXPECT_EQ(att.v_n(), Vec3::Zero());
  att.step(Vec3::Zero(), Vec3(100.0, 0.0, 0.0), 0.01);
  EXPECT_EQ(att.v_n(), Vec3::Zero());
  EXPECT_EQ(att.lat(), kLat);
}

TEST(Attitude, NonPositiveIntervalIsIgnored) {
  const Quat q0 = q_b_n_from_euler({0.3, 0.2, 0.1});
  AttitudeIntegrator att(options(Source::kAccelerometers));
  att.init(q0, kLat, kH);
  att.step(Vec3(1.0, 2.0, 3.0), Vec3(1.0, 2.0, 3.0), 0.0);
  att.step(Vec3(1.0, 2.0, 3.0), Vec3(1.0, 2.0, 3.0), -0.01);
  att.step(Vec3(1.0, 2.0, 3.0), Vec3(1.0, 2.0, 3.0), std::nan(""));
  EXPECT_LT(angle_between(att.q_b_n(), q0), 1e-15);
  EXPECT_EQ(att.v_n(), Vec3::Zero());
}

// ---- Single-IMU baseline -------------------------------------------------------------

TEST(SingleImuBaseline, RecoversAConstantBiasAndHoldsHeading) {
  // GIVEN one body-fixed IMU at rest with a known constant gyro bias and no noise
  const Euler e0{40.0 * kDeg, 3.0 * kDeg, -2.0 * kDeg};
  const Quat q0 = q_b_n_from_euler(e0);
  const Vec3 bias = Vec3(0.01, -0.02, 0.015) * kDeg;  // rad/s
  const Vec3 gyro = q0.conjugate() * earth::omega_ie_n(kLat) + bias;
  const Vec3 acc = q0.conjugate() * (-earth::gravity_n(kLat, kH));
  const double dt = 0.01, still_s = 600.0;
  SingleImuBaseline base(options(Source::kAccelerometers), kLat, kH, e0.heading, still_s);
  EXPECT_FALSE(base.initialised());
  EXPECT_EQ(base.bias(), Vec3::Zero());
  // WHEN the still period passes
  int n = 0;
  for (; n < 60000; ++n) {
    EXPECT_FALSE(base.initialised()) << n;
    base.step(gyro, acc, dt);
  }
  // THEN it is initialised exactly at the end of it, levelled, with the bias recovered
  ASSERT_TRUE(base.initialised());
  EXPECT_LT((base.bias() - bias).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(angle_between(base.q_b_n(), q0), 1e-12);
  // WHEN it then integrates for 600 s
  for (; n < 120000; ++n) base.step(gyro, acc, dt);
  // THEN heading (and the whole attitude) is held
  const Euler e = base.euler();
  EXPECT_NEAR(wrap_pi(e.heading - e0.heading), 0.0, 1e-8);
  EXPECT_NEAR(e.pitch, e0.pitch, 1e-8);
  EXPECT_NEAR(e.roll, e0.roll, 1e-8);
}

TEST(SingleImuBaseline, LargeRawBiasAndVaryingIntervals) {
  // GIVEN a raw MPU6050-size bias (20 °/s) and uneven sample intervals
  const Euler e0{-100.0 * kDeg, -10.0 * kDeg, 15.0 * kDeg};
  const Quat q0 = q_b_n_from_euler(e0);
  const Vec3 bias = Vec3(20.0, -15.0, 5.0) * kDeg;
  const Vec3 gyro = q0.conjugate() * earth::omega_ie_n(kLat) + bias;
  const Vec3 acc = q0.conjugate() * (-earth::gravity_n(kLat, kH));
  SingleImuBaseline base(options(Source::kNone), kLat, kH, e0.heading, 10.0);
  double t = 0.0;
  int i = 0;
  while (!base.initialised()) {
    const double dt = (i++ % 2 == 0) ? 0.009 : 0.011;
    base.step(gyro, acc, dt);
    t += dt;
  }
  // WHEN the still period ends THEN it was within half an interval of its nominal end
  EXPECT_NEAR(t, 10.0, 0.006);
  EXPECT_LT((base.bias() - bias).cwiseAbs().maxCoeff(), 1e-9);
  // and a further 100 s keep the attitude
  for (int k = 0; k < 10000; ++k) base.step(gyro, acc, 0.01);
  EXPECT_LT(angle_between(base.q_b_n(), q0), 1e-8);
}

TEST(SingleImuBaseline, BeforeInitialisationReportsTheLevelledRunningMean) {
  const Euler e0{1.0, 0.1, -0.2};
  const Quat q0 = q_b_n_from_euler(e0);
  SingleImuBaseline base(options(Source::kNone), kLat, kH, e0.heading, 60.0);
  EXPECT_LT(angle_between(base.q_b_n(), q_b_n_from_euler({e0.heading, 0.0, 0.0})), 1e-15);
  base.step(Vec3::Zero(), q0.conjugate() * Vec3(0.0, 0.0, 9.8), 0.01);
  EXPECT_FALSE(base.initialised());
  EXPECT_LT(angle_between(base.q_b_n(), q0), 1e-12);
}

}  // namespace
}  // namespace twinspin
