// The GNSS-aided mode (MODEL.md §8, eq. (7)): the velocity rows against numeric
// derivatives of the mechanisation and against two integrators with a known attitude
// error (the signs), then the estimator on the rig simulator with simulated fixes:
// heading under turns, outliers, an outage, the mode and the counters, and NEES.
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "fusion/attitude.h"
#include "fusion/earth.h"
#include "fusion/error_filter.h"
#include "fusion/twin_estimator.h"
#include "sensors/sim/gnss_simulator.h"
#include "sensors/sim/rig_simulator.h"

namespace twinspin {
namespace {

using namespace state;

// --- The filter's rows -------------------------------------------------------------------

// A step input with only the velocity rows (no attitude gyro terms, zero rates).
FilterInput velocity_only_input(const Vec3& f_n, double lat, double dt) {
  FilterInput in;
  in.dt = dt;
  in.enc_a_valid = in.enc_b_valid = false;
  in.velocity_active = true;
  in.f_n = f_n;
  const double r_lambda = earth::prime_vertical_radius(lat);
  in.transport = Vec3(1.0 / earth::meridian_radius(lat), 1.0 / r_lambda, std::tan(lat) / r_lambda);
  in.coriolis_u = 2.0 * earth::kOmega * std::sin(lat);
  return in;
}

TEST(GnssAidedRows, AreTheDerivativesOfTheMechanisation) {
  // The error dynamics of the mechanisation (attitude.cpp) at rest, v = 0: the computed
  // velocity integrates f^_n = exp([[psi]]) f_n with Coriolis 2 omega_ie x v^, and the
  // computed n frame turns by omega_en_n(v^); psi_dot = -(omega_en(v^) - omega_en(v)).
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    const double lat = 1.2 * u(rng);
    const Vec3 f_n(3.0 * u(rng), 3.0 * u(rng), 9.8 + u(rng));
    auto error_rates = [&](const Vec3& psi, const Eigen::Vector2d& dv) {
      const Vec3 v_hat(dv.x(), dv.y(), 0.0);
      const Vec3 f_hat = quat_from_rotvec(psi) * f_n;
      const Vec3 a_err = f_hat - f_n - (2.0 * earth::omega_ie_n(lat)).cross(v_hat);
      Eigen::Matrix<double, 5, 1> r;
      r.head<3>() = -(earth::omega_en_n(lat, 0.0, v_hat) - earth::omega_en_n(lat, 0.0, Vec3::Zero()));
      r.tail<2>() = a_err.head<2>();
      return r;
    };
    const double dt = 0.01;
    const StepModel m = build_step_model(FilterVec::Zero(), velocity_only_input(f_n, lat, dt), ErrorFilterOptions{});
    ASSERT_EQ(m.n_dyn, kMaxDynRows);
    for (int col = 0; col < 5; ++col) {
      Vec3 psi = Vec3::Zero();
      Eigen::Vector2d dv = Eigen::Vector2d::Zero();
      const double h = col < 3 ? 1e-6 : 1e-2;
      Eigen::Matrix<double, 5, 1> d;
      if (col < 3) {
        psi(col) = h;
        d = error_rates(psi, dv);
        psi(col) = -h;
        d -= error_rates(psi, dv);
      } else {
        dv(col - 3) = h;
        d = error_rates(psi, dv);
        dv(col - 3) = -h;
        d -= error_rates(psi, dv);
      }
      d /= 2.0 * h;
      for (int row = 0; row < 5; ++row) {
        // rows 2..6 of A_rows are psi_E, psi_N, psi_U, dV_E, dV_N; columns kPsi .. kDV + 1.
        const double a = (m.A_rows(2 + row, kPsi + col) - (row == col ? 1.0 : 0.0)) / dt;
        EXPECT_NEAR(a, d(row), 1e-9 * (1.0 + std::abs(d(row))))
            << "trial " << trial << " row " << row << " col " << col;
      }
    }
  }
}

// Two integrators over 60 s with the same rates and specific force: the "true" one, and
// one started with an attitude error psi0 and a velocity error dv0. The filter's mean,
// propagated from [psi0, dv0] with the same inputs, must predict their difference.
struct TwoIntegrators {
  Vec3 psi;            // rotation vector of C^_b_n C_b_n^T
  Eigen::Vector2d dv;  // v^ - v
  Vec3 psi_predicted;  // the filter's mean
  Eigen::Vector2d dv_predicted;
};

TwoIntegrators run_two_integrators(const Vec3& psi0, const Eigen::Vector2d& dv0, const Vec3& f_n0) {
  const double lat = 59.94 * kDeg, dt = 0.01;
  AttitudeIntegrator truth, computed;
  const Quat q0 = q_b_n_from_euler({0.3, 0.05, -0.04});
  const Vec3 v0(1.0, 2.0, 0.0);
  truth.init(q0, lat, 0.0, v0);
  computed.init(quat_from_rotvec(psi0) * q0, lat, 0.0, v0 + Vec3(dv0.x(), dv0.y(), 0.0));
  truth.set_vertical_transport(true);
  computed.set_vertical_transport(true);
  // The body holds its attitude against the true n frame (omega_ib = omega_in in body axes).
  const Vec3 f_b = q0.conjugate() * f_n0;
  ErrorFilter filter;
  FilterVec x = FilterVec::Zero();
  x.segment<3>(kPsi) = psi0;
  x.segment<2>(kDV) = dv0;
  filter.reset(x, filter.initial_covariance());
  for (int k = 0; k < 6000; ++k) {
    const Quat q = truth.q_b_n();
    const Vec3 omega_in = earth::omega_ie_n(truth.lat()) + earth::omega_en_n(truth.lat(), 0.0, truth.v_n());
    const Vec3 omega_b = q.conjugate() * omega_in;
    truth.step(omega_b, f_b, dt);
    computed.step(omega_b, f_b, dt);
    FilterInput in = velocity_only_input(truth.q_b_n() * f_b, truth.lat(), dt);
    // (zero gyro readings and no attitude rows: only the velocity and psi rows move)
    filter.step(in);
  }
  TwoIntegrators r;
  r.psi = rotvec_from_quat(computed.q_b_n() * truth.q_b_n().conjugate());
  r.dv = (computed.v_n() - truth.v_n()).head<2>();
  r.psi_predicted = filter.x().segment<3>(kPsi);
  r.dv_predicted = filter.x().segment<2>(kDV);
  return r;
}

TEST(GnssAidedRows, SignsAgreeWithAKnownAttitudeError) {
  // GIVEN a tilt and heading error of 1 mrad each and a horizontal specific force
  const Vec3 psi0(1e-3, -1e-3, 1e-3);
  const TwoIntegrators r = run_two_integrators(psi0, Eigen::Vector2d::Zero(), Vec3(0.8, -0.5, 9.82));
  // THEN the velocity error grows as dV_E_dot = psi_N f_U - psi_U f_N, dV_N_dot = psi_U
  // f_E - psi_E f_U (about 0.6 m/s in 60 s), as the filter predicts, to 2 %
  EXPECT_GT(r.dv.norm(), 0.5);
  EXPECT_LT((r.dv_predicted - r.dv).norm(), 0.02 * r.dv.norm())
      << r.dv.transpose() << " vs " << r.dv_predicted.transpose();
  EXPECT_LT((r.psi_predicted - r.psi).norm(), 0.02 * psi0.norm());
}

TEST(GnssAidedRows, VelocityErrorTurnsTheNavigationFrame) {
  // GIVEN a velocity error of 5 m/s east and -3 m/s north and no attitude error
  const Eigen::Vector2d dv0(5.0, -3.0);
  const TwoIntegrators r = run_two_integrators(Vec3::Zero(), dv0, Vec3(0.0, 0.0, 9.82));
  // THEN psi_dot = [dV_N / R_phi, -dV_E / R_lambda, -dV_E tan(lat) / R_lambda]: after 60 s
  // psi ~ [-2.8e-5, -4.7e-5, -8.1e-5] rad, the filter's prediction within 3 %
  EXPECT_GT(r.psi.norm(), 5e-5);
  EXPECT_LT(r.psi.z(), 0.0);
  EXPECT_LT((r.psi_predicted - r.psi).norm(), 0.03 * r.psi.norm())
      << r.psi.transpose() << " vs " << r.psi_predicted.transpose();
  EXPECT_LT((r.dv_predicted - r.dv).norm(), 0.02 * dv0.norm());
}

// --- The estimator on the simulator ------------------------------------------------------

struct Scenario {
  double still = 30.0;
  double duration = 150.0;
  double moving_speed = 8.0;  // m/s along the heading in the turns profile
  sim::GnssOptions gnss;
  std::uint64_t seed = 1;
  double nis_gate = GnssOptions{}.nis_gate;
};

struct SimRun {
  std::vector<Estimate> estimates;
  std::vector<TruthRow> truth;
  std::vector<Mat3> P_psi;  // the psi covariance at each sample
  EstimatorStats stats;
  GnssStatus gnss_end;
  std::uint64_t outliers = 0;
};

// Turns with 8 m/s ground speed: 1.4 m/s^2 of centripetal acceleration while turning.
SimRun run(const Scenario& sc, bool use_gnss, double heading_error = 0.0) {
  sim::SimOptions so;
  so.seed = sc.seed;
  so.duration = sc.duration;
  so.profile.kind = sim::ProfileKind::kTurns;
  so.profile.still_duration = sc.still;
  so.profile.moving_speed = sc.moving_speed;
  sim::RigSimulator rig(so);
  sim::GnssSimulator rx(sc.gnss, sc.seed + 100);
  EstimatorOptions eo;
  eo.initial_heading = heading_error;  // the true initial heading is 0
  eo.gnss.nis_gate = sc.nis_gate;
  TwinEstimator est(eo);
  SimRun r;
  SyncedSample s;
  TruthRow t;
  sim::TruthRates rates;
  GnssFix fix;
  Estimate e;
  while (rig.next(s, t, rates)) {
    if (rx.sample(s.t, rates.position, t.v_n.value_or(Vec3::Zero()), fix) && use_gnss) est.add_gnss(fix);
    est.process(s, e);
    r.estimates.push_back(e);
    r.truth.push_back(t);
    r.P_psi.push_back(est.bank().psi_covariance());
  }
  r.stats = est.stats();
  r.gnss_end = est.gnss_status();
  r.outliers = rx.outliers();
  return r;
}

Vec3 psi_error(const Estimate& e, const TruthRow& t) { return rotvec_from_quat(e.q_b_n * t.q_b_n.conjugate()); }

Scenario gnss_scenario(double rate_hz = 5.0) {
  Scenario sc;
  sc.gnss.rate_hz = rate_hz;
  sc.gnss.sigma_v = 0.1;
  return sc;
}

TEST(GnssAidedEstimator, HeadingConvergesInTurns) {
  // GIVEN turns at 8 m/s after 30 s still, the initial heading 1 deg wrong (its sigma)
  const Scenario sc = gnss_scenario();
  const SimRun aided = run(sc, true, 1.0 * kDeg);
  const SimRun alone = run(sc, false, 1.0 * kDeg);
  // THEN with GNSS velocity the mode is gnss_aided, the heading error at the end is within
  // 3 sigma and both are far below the autonomous run's (which keeps its 1 deg)
  const Estimate& ea = aided.estimates.back();
  const Estimate& eu = alone.estimates.back();
  EXPECT_EQ(ea.mode, Mode::kGnssAided);
  EXPECT_EQ(eu.mode, Mode::kAutonomous);
  const double err_a = std::abs(wrap_pi(ea.euler.heading - aided.truth.back().euler.heading));
  const double err_u = std::abs(wrap_pi(eu.euler.heading - alone.truth.back().euler.heading));
  EXPECT_LT(err_a, 3.0 * ea.sigma_euler.heading) << err_a / kDeg << " deg, sigma " << ea.sigma_euler.heading / kDeg;
  EXPECT_LT(ea.sigma_euler.heading, 0.3 * eu.sigma_euler.heading);
  EXPECT_LT(err_a, 0.3 * err_u) << err_a / kDeg << " vs " << err_u / kDeg << " deg";
  // and tilt within 3 sigma
  EXPECT_LT(std::abs(ea.euler.pitch - aided.truth.back().euler.pitch), 3.0 * ea.sigma_euler.pitch);
  EXPECT_LT(std::abs(wrap_pi(ea.euler.roll - aided.truth.back().euler.roll)), 3.0 * ea.sigma_euler.roll);
  EXPECT_GT(aided.stats.gnss_used, 550u);
  EXPECT_EQ(aided.stats.gnss_rejected_gate, 0u);
  EXPECT_GT(aided.gnss_end.sigma_velocity.x(), 0.0);
  EXPECT_LT(aided.gnss_end.sigma_velocity.x(), 0.2);
}

// RMS of the attitude error (rotation vector against the truth) once aided, and the
// largest psi NEES there, of a run.
struct AttitudeErrorStats {
  double rms = 0.0;  // rad
  double max_nees = 0.0;
};
AttitudeErrorStats attitude_error_stats(const SimRun& r) {
  AttitudeErrorStats st;
  std::size_t n = 0;
  for (std::size_t k = 0; k < r.estimates.size(); k += 10) {
    if (r.estimates[k].mode != Mode::kGnssAided) continue;
    const Vec3 d = psi_error(r.estimates[k], r.truth[k]);
    st.rms += d.squaredNorm();
    st.max_nees = std::max(st.max_nees, d.dot(r.P_psi[k].ldlt().solve(d)));
    ++n;
  }
  st.rms = std::sqrt(st.rms / static_cast<double>(n));
  return st;
}

TEST(GnssAidedEstimator, OutliersAreRejectedAndCounted) {
  // GIVEN 10 Hz fixes of which 3 % carry a 5 m/s error per component (the simulator's
  // noise sequence changes with the outlier draws, so the clean run is another sequence)
  Scenario sc = gnss_scenario(10.0);
  const SimRun clean = run(sc, true);
  sc.gnss.outlier_probability = 0.03;
  const SimRun dirty = run(sc, true);
  sc.nis_gate = 1e12;
  const SimRun ungated = run(sc, true);
  // THEN nearly every outlier fails the gate (a 5 m/s draw can be small) and almost no
  // good fix does
  ASSERT_GT(dirty.outliers, 20u);
  EXPECT_GE(dirty.stats.gnss_rejected_gate, dirty.outliers * 8 / 10);
  EXPECT_LE(dirty.stats.gnss_rejected_gate, dirty.outliers + 5);
  EXPECT_EQ(ungated.stats.gnss_rejected_gate, 0u);
  // and the attitude error is that of a clean run and consistent with its sigma
  // (NEES of 3 dof below 16.3, the 99.9 % point, at every sample), unlike without the gate
  const AttitudeErrorStats c = attitude_error_stats(clean), d = attitude_error_stats(dirty),
                           u = attitude_error_stats(ungated);
  EXPECT_LT(d.rms, 1.5 * c.rms) << d.rms / kDeg << " vs clean " << c.rms / kDeg << " deg";
  EXPECT_LT(d.max_nees, 16.3);
  EXPECT_GT(u.rms, 1.25 * d.rms) << u.rms / kDeg << " ungated vs " << d.rms / kDeg << " deg";
}

TEST(GnssAidedEstimator, OutageFallsBackWithoutAJump) {
  // GIVEN fixes at 5 Hz with an outage from 80 s to 110 s
  Scenario sc = gnss_scenario();
  sc.gnss.outages = {{80.0, 110.0}};
  const SimRun r = run(sc, true);
  // THEN the mode is aided before, autonomous from timeout after the last fix (plus the
  // filter's lag) until the first fix after the outage, aided again at the end
  std::size_t switch_k = 0;
  for (std::size_t k = 1; k < r.estimates.size(); ++k) {
    if (r.estimates[k - 1].mode == Mode::kGnssAided && r.estimates[k].mode == Mode::kAutonomous) {
      ASSERT_EQ(switch_k, 0u) << "a second fall-back at " << r.estimates[k].t;
      switch_k = k;
    }
  }
  ASSERT_GT(switch_k, 0u);
  EXPECT_NEAR(r.estimates[switch_k].t, 80.0 + 2.0 + 0.25, 0.3);
  EXPECT_EQ(r.estimates[static_cast<std::size_t>(100.0 * 100)].mode, Mode::kAutonomous);
  EXPECT_EQ(r.estimates.back().mode, Mode::kGnssAided);
  // and the published attitude does not jump at the switch: its change over that sample
  // is below 10x the mean change over the 20 samples before
  auto change = [&](std::size_t k) {
    return rotvec_from_quat(r.estimates[k].q_b_n * r.estimates[k - 1].q_b_n.conjugate()).norm();
  };
  double mean = 0.0;
  for (std::size_t k = switch_k - 20; k < switch_k; ++k) mean += change(k) / 20.0;
  EXPECT_LT(change(switch_k), 10.0 * mean);
  EXPECT_LT(change(switch_k + 1), 10.0 * mean);
}

TEST(GnssAidedEstimator, InaccurateFixesAreRejectedByAccuracy) {
  // GIVEN fixes that report sigma_v 2 m/s (above the 1 m/s limit)
  sim::SimOptions so;
  so.duration = 40.0;
  so.profile.still_duration = 20.0;
  sim::RigSimulator rig(so);
  TwinEstimator est;
  SyncedSample s;
  TruthRow t;
  Estimate e;
  int k = 0;
  while (rig.next(s, t)) {
    if (++k % 20 == 0) {
      GnssFix fix;
      fix.t = s.t;
      fix.v_n = t.v_n.value_or(Vec3::Zero());
      fix.sigma_v = 2.0;
      est.add_gnss(fix);
    }
    est.process(s, e);
  }
  // THEN none is used, the mode stays autonomous, and they are counted
  EXPECT_EQ(e.mode, Mode::kAutonomous);
  EXPECT_EQ(est.stats().gnss_used, 0u);
  EXPECT_GT(est.stats().gnss_rejected_accuracy, 80u);
  // (the last few are still waiting for the filter's time at the end)
  EXPECT_GE(est.stats().gnss_rejected_accuracy + est.stats().gnss_dropped + 3, est.stats().gnss_fixes);
  EXPECT_FALSE(est.gnss_status().aided);
}

TEST(GnssAidedEstimator, AttitudeErrorIsConsistent) {
  // GIVEN 4 seeds of the turns run with 5 Hz fixes
  // THEN the psi NEES averaged over seeds and over the last 60 s (every 5 s) is near its
  // 3 degrees of freedom: within [0.3, 3] x 3 (loose: 4 seeds, correlated in time)
  double nees = 0.0;
  int n = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    Scenario sc = gnss_scenario();
    sc.seed = seed;
    const SimRun r = run(sc, true);
    for (std::size_t k = r.estimates.size() - 6000; k < r.estimates.size(); k += 500) {
      const Vec3 d = psi_error(r.estimates[k], r.truth[k]);
      nees += d.dot(r.P_psi[k].ldlt().solve(d));
      ++n;
    }
  }
  nees /= n;
  EXPECT_GT(nees, 0.3 * 3.0);
  EXPECT_LT(nees, 3.0 * 3.0);
}

}  // namespace
}  // namespace twinspin
