// Simulator + attitude code end to end: with error-free sensors, the simulated gyro
// readings integrated by AttitudeIntegrator must reproduce the simulator's own truth.
// This closes the loop between the two independent implementations of the kinematics
// (sensors/sim/ builds the readings from the Euler-angle laws; fusion/ integrates them).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <iostream>

#include <gtest/gtest.h>

#include "fusion/attitude.h"
#include "fusion/frames.h"
#include "fusion/rate_model.h"
#include "fusion/state_layout.h"
#include "fusion/synced_sample.h"
#include "sensors/sim/rig_simulator.h"
#include "sensors/sim/sim_options.h"
#include "sensors/truth_types.h"

namespace twinspin::sim {
namespace {

using Law = motor::ModulationLaw;
using Source = AttitudeOptions::VelocitySource;

constexpr double kToleranceDeg = 0.01;

/// The paper scenario (MODEL.md §10, 3600 s at 100 Hz) with ideal sensors.
SimOptions ideal_paper_scenario(bool tables_turning) {
  SimOptions o;  // defaults: paper profile, 3600 s, 100 Hz, sine table laws
  o.errors_enabled = false;
  if (!tables_turning) {
    o.table_a.kind = Law::Kind::kStopped;
    o.table_b.kind = Law::Kind::kStopped;
  }
  return o;
}

/// Largest absolute errors over the run, rad (and rad/s for the rate).
struct MaxErrors {
  double heading = 0.0, pitch = 0.0, roll = 0.0;
  double rate = 0.0;         // max |omega used - exact interval mean omega_ib_b|
  double rate_mean_x = 0.0;  // mean of the rate error per axis (a bias would drift)
  double rate_mean_y = 0.0;
  double rate_mean_z = 0.0;
  std::size_t samples = 0;
};

enum class RateFrom {
  kImuAOnly,       // tables stopped: IMU A's sensor axes are the body axes
  kBothImusModel,  // twinspin::body_rate at the true interval-midpoint table angles
};

/// GIVEN the options, WHEN every sample's body rate (formed as `from` says) is integrated
/// from the true attitude at t = 0 with the true velocity fed in, THEN return the largest
/// Euler-angle errors against the truth rows (and the rate errors against the exact
/// interval means of the simulator's side channel).
MaxErrors integrate_against_truth(const SimOptions& o, RateFrom from) {
  RigSimulator sim(o);
  EXPECT_EQ(sim.delta(), 0.0);  // errors disabled: no assembly angle either

  AttitudeOptions ao;
  ao.velocity_source = Source::kExternal;
  AttitudeIntegrator att(ao);
  const MotionState m0 = sim.profile().at(0.0);
  att.init(q_b_n_from_euler(m0.euler), o.lat, o.height, m0.v_n);

  const StateVec x = StateVec::Zero();  // zero errors
  double phi_a_prev = o.table_a.angle(0.0), phi_b_prev = o.table_b.angle(0.0);
  double t_prev = 0.0;

  MaxErrors e;
  Vec3 rate_err_sum = Vec3::Zero();
  SyncedSample s;
  TruthRow truth;
  TruthRates rates;
  while (sim.next(s, truth, rates)) {
    Vec3 omega;
    if (from == RateFrom::kImuAOnly) {
      omega = s.gyro_a;
    } else {
      RateReadings j;
      j.gyro_a = j.gyro_a_f = s.gyro_a;
      j.gyro_b = j.gyro_b_f = s.gyro_b;
      const double phi_a_mid = 0.5 * (phi_a_prev + truth.phi_a);
      const double phi_b_mid = 0.5 * (phi_b_prev + truth.phi_b);
      omega = body_rate(x, phi_a_mid, phi_b_mid, j, RateSource::kBothImus);
    }
    phi_a_prev = truth.phi_a;
    phi_b_prev = truth.phi_b;
    const Vec3 rate_err = omega - rates.omega_ib_b_mean;
    e.rate = std::max(e.rate, rate_err.cwiseAbs().maxCoeff());
    rate_err_sum += rate_err;

    EXPECT_TRUE(truth.v_n.has_value());
    if (truth.v_n) att.set_velocity(*truth.v_n);  // v at t_k; the step uses the trapezoid
    att.step(omega, Vec3::Zero(), s.t - t_prev);
    t_prev = s.t;

    const Euler est = att.euler();
    e.heading = std::max(e.heading, std::abs(wrap_pi(est.heading - truth.euler.heading)));
    e.pitch = std::max(e.pitch, std::abs(est.pitch - truth.euler.pitch));
    e.roll = std::max(e.roll, std::abs(wrap_pi(est.roll - truth.euler.roll)));
    ++e.samples;
  }
  const Vec3 mean = rate_err_sum / static_cast<double>(std::max<std::size_t>(e.samples, 1));
  e.rate_mean_x = mean.x();
  e.rate_mean_y = mean.y();
  e.rate_mean_z = mean.z();
  return e;
}

void report(const char* name, const MaxErrors& e) {
  std::cout << name << ": max |error| heading " << e.heading / kDeg << " deg, pitch " << e.pitch / kDeg << " deg, roll "
            << e.roll / kDeg << " deg; max |rate error| " << e.rate << " rad/s, mean rate error (" << e.rate_mean_x
            << ", " << e.rate_mean_y << ", " << e.rate_mean_z << ") rad/s over " << e.samples << " samples\n";
}

TEST(SimAttitude, ErrorFreeImuAWithStoppedTablesReproducesTruthFor1h) {
  // GIVEN the paper scenario, 3600 s at 100 Hz, ideal sensors, both tables stopped
  const SimOptions o = ideal_paper_scenario(false);
  // WHEN IMU A's gyro (body-fixed with its table stopped) is integrated from the true
  // initial attitude, with the true velocity for the transport rate
  const MaxErrors e = integrate_against_truth(o, RateFrom::kImuAOnly);
  report("IMU A, tables stopped", e);
  // THEN heading, pitch and roll stay within 0.01 deg of the truth for the whole hour
  EXPECT_EQ(e.samples, 360000u);
  EXPECT_LT(e.heading, kToleranceDeg * kDeg);
  EXPECT_LT(e.pitch, kToleranceDeg * kDeg);
  EXPECT_LT(e.roll, kToleranceDeg * kDeg);
  // AND the reading is the exact interval mean of the body rate
  EXPECT_LT(e.rate, 1e-12);
}

TEST(SimAttitude, ErrorFreeTwinRateWithTurningTablesReproducesTruthFor1h) {
  // GIVEN the same scenario with both tables turning (default sine laws)
  const SimOptions o = ideal_paper_scenario(true);
  // WHEN the body rate is formed from IMU A and B through the estimator's corrected-rate
  // formula (zero errors, true table angles at the interval midpoint, taken as the mean
  // of the two end-point angles) and integrated as above
  const MaxErrors e = integrate_against_truth(o, RateFrom::kBothImusModel);
  report("IMU A + B, tables turning", e);
  // THEN the attitude still stays within 0.01 deg of the truth for the whole hour
  EXPECT_EQ(e.samples, 360000u);
  EXPECT_LT(e.heading, kToleranceDeg * kDeg);
  EXPECT_LT(e.pitch, kToleranceDeg * kDeg);
  EXPECT_LT(e.roll, kToleranceDeg * kDeg);
  // AND the formed rate differs from the exact interval mean only by the second-order
  // sampling term: the mean of C(phi(t)) J(t) over the interval is not C(phi_mid) J_mean
  // (difference ~ dt^2/12 phi_dot^2 |omega|, measured 4.2e-7 rad/s at the peaks; the
  // mean-of-end-points vs exact midpoint angle adds only ~dt^2/8 phi_ddot, 2e-6 rad).
  // It oscillates with the table and body motion, so its mean is ~1e-9 rad/s.
  EXPECT_LT(e.rate, 1e-6);
  EXPECT_LT(std::abs(e.rate_mean_x) + std::abs(e.rate_mean_y) + std::abs(e.rate_mean_z), 1e-8);
}

}  // namespace
}  // namespace twinspin::sim
