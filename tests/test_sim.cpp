// The rig simulator (sensors/sim/): motion profiles, truth kinematics, sensor errors,
// sampling convention and reproducibility. Every test is seeded and deterministic.
#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fusion/earth.h"
#include "fusion/frames.h"
#include "fusion/truth_model.h"
#include "fusion/units.h"
#include "sensors/sim/encoder_model.h"
#include "sensors/sim/kinematics.h"
#include "sensors/sim/motion_profile.h"
#include "sensors/sim/normal_stream.h"
#include "sensors/sim/profiles.h"
#include "sensors/sim/rig_simulator.h"
#include "sensors/sim/sim_options.h"

namespace twinspin::sim {
namespace {

constexpr double kPi = std::numbers::pi;

using Law = motor::ModulationLaw;

Law stopped() {
  Law law;
  law.kind = Law::Kind::kStopped;
  return law;
}

// Every value of a sample row and a truth row, in a fixed order.
std::vector<double> flatten(const SyncedSample& s, const TruthRow& r) {
  std::vector<double> v = {s.t,         s.enc_a,         s.enc_b,       s.temp_a,     s.temp_b,
                           r.t,         r.euler.heading, r.euler.pitch, r.euler.roll, r.q_b_n.w(),
                           r.q_b_n.x(), r.q_b_n.y(),     r.q_b_n.z(),   r.phi_a,      r.phi_b};
  for (const Vec3* x : {&s.gyro_a, &s.acc_a, &s.gyro_b, &s.acc_b, &r.bias_a, &r.bias_b}) {
    v.insert(v.end(), x->data(), x->data() + 3);
  }
  if (r.v_n) v.insert(v.end(), r.v_n->data(), r.v_n->data() + 3);
  return v;
}

std::vector<std::vector<double>> run_rows(const SimOptions& o) {
  RigSimulator sim(o);
  std::vector<std::vector<double>> rows;
  SyncedSample s;
  TruthRow r;
  while (sim.next(s, r)) rows.push_back(flatten(s, r));
  return rows;
}

SimOptions short_paper(double duration = 20.0) {
  SimOptions o;
  o.duration = duration;
  o.profile.still_duration = 5.0;  // some motion inside the 20 s
  return o;
}

// Sample statistics.
struct Stats {
  double n = 0.0, sum = 0.0, sum2 = 0.0;
  void add(double x) {
    n += 1.0;
    sum += x;
    sum2 += x * x;
  }
  [[nodiscard]] double mean() const { return sum / n; }
  [[nodiscard]] double sigma() const { return std::sqrt((sum2 - sum * sum / n) / (n - 1.0)); }
};

// ---- reproducibility -----------------------------------------------------------------

TEST(SimRepeat, SameSeedGivesBitIdenticalStreams) {
  // GIVEN two simulators with the same options (paper scenario, errors on)
  const SimOptions o = short_paper();
  // WHEN both run 20 s
  const auto a = run_rows(o);
  const auto b = run_rows(o);
  // THEN every value of every row is bit-identical
  ASSERT_EQ(a.size(), 2000u);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].size(), b[k].size());
    for (std::size_t i = 0; i < a[k].size(); ++i) ASSERT_EQ(a[k][i], b[k][i]) << "row " << k << " value " << i;
  }
}

TEST(SimRepeat, DifferentSeedsDiffer) {
  SimOptions o = short_paper(1.0);
  const auto a = run_rows(o);
  o.seed = 2;
  const auto b = run_rows(o);
  ASSERT_EQ(a.size(), b.size());
  RigSimulator s1(short_paper(1.0));
  SimOptions o2 = short_paper(1.0);
  o2.seed = 2;
  RigSimulator s2(o2);
  EXPECT_NE(s1.delta(), s2.delta());
  EXPECT_NE(s1.constants().C_a, s2.constants().C_a);
  // Gyro (index 15..17), accel, encoder values of every row differ.
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_NE(a[k][15], b[k][15]);  // gyro_a_x
    EXPECT_NE(a[k][21], b[k][21]);  // gyro_b_x
    EXPECT_NE(a[k][18], b[k][18]);  // acc_a_x
  }
}

TEST(SimRepeat, ChangingOneSourceLeavesTheOthersAlone) {
  // GIVEN a run, and the same run with a different IMU A gyro noise and explicit IMU B errors
  SimOptions o = short_paper(2.0);
  SimOptions p = o;
  p.gyro_noise_a *= 3.0;
  RigSimulator first(o);
  p.imu_b_errors = first.imu_b_errors();  // the same values, but given explicitly
  RigSimulator sa(o), sb(p);
  SyncedSample a, b;
  TruthRow ra, rb;
  bool gyro_a_differs = false;
  while (sa.next(a, ra)) {
    ASSERT_TRUE(sb.next(b, rb));
    // THEN everything except IMU A's gyro is identical
    EXPECT_EQ(a.gyro_b, b.gyro_b);
    EXPECT_EQ(a.acc_a, b.acc_a);
    EXPECT_EQ(a.acc_b, b.acc_b);
    EXPECT_EQ(a.enc_a, b.enc_a);
    EXPECT_EQ(a.enc_b, b.enc_b);
    EXPECT_EQ(ra.bias_a, rb.bias_a);
    EXPECT_EQ(ra.bias_b, rb.bias_b);
    gyro_a_differs = gyro_a_differs || a.gyro_a != b.gyro_a;
  }
  EXPECT_TRUE(gyro_a_differs);
}

TEST(SimRepeat, NormalStreamsAreSaltedPerSource) {
  NormalStream a(7, NoiseSource::kGyroNoiseA), b(7, NoiseSource::kGyroNoiseB), c(7, NoiseSource::kGyroNoiseA);
  const double xa = a.normal(), xb = b.normal(), xc = c.normal();
  EXPECT_NE(xa, xb);
  EXPECT_EQ(xa, xc);
}

// ---- kinematics ----------------------------------------------------------------------

TEST(SimKinematics, EulerRateMapMatchesCentralDifferenceOfCbn) {
  // omega_nb_b from d C_b_n / dt = C_b_n [[omega]], differenced over a grid of attitudes.
  NormalStream rng(11, NoiseSource::kProfile);
  const double h = 1e-6;
  for (int i = 0; i < 500; ++i) {
    const Euler e{(2.0 * rng.uniform() - 1.0) * kPi, (2.0 * rng.uniform() - 1.0) * 1.4,
                  (2.0 * rng.uniform() - 1.0) * kPi};
    const Euler r{rng.normal(), rng.normal(), rng.normal()};
    auto at = [&](double dt) {
      return C_b_n_from_euler({e.heading + r.heading * dt, e.pitch + r.pitch * dt, e.roll + r.roll * dt});
    };
    const Mat3 W = C_b_n_from_euler(e).transpose() * (at(h) - at(-h)) / (2.0 * h);
    const Vec3 w_fd(W(2, 1), W(0, 2), W(1, 0));
    EXPECT_LT((W + W.transpose()).cwiseAbs().maxCoeff(), 1e-8);  // skew, as it must be
    EXPECT_LT((omega_nb_b_from_euler_rates(e, r) - w_fd).norm(), 1e-8) << "case " << i;
  }
}

TEST(SimKinematics, HeadingRateTowardsEastIsNegativeZRate) {
  const Vec3 w = omega_nb_b_from_euler_rates({}, Euler{0.1, 0.0, 0.0});
  EXPECT_NEAR((w - Vec3(0.0, 0.0, -0.1)).norm(), 0.0, 1e-16);
}

TEST(SimKinematics, SpecificForceAtRestIsMinusGravityRotated) {
  // GIVEN a still base at a tilted attitude, ideal sensors, stopped tables
  SimOptions o;
  o.duration = 2.0;
  o.profile.kind = ProfileKind::kStill;
  o.profile.initial = Euler{30.0 * kDeg, 10.0 * kDeg, -20.0 * kDeg};
  o.errors_enabled = false;
  o.table_a = stopped();
  o.table_b = stopped();
  RigSimulator sim(o);
  SyncedSample s;
  TruthRow r;
  const double g = earth::normal_gravity(o.lat, o.height);
  const Mat3 C_n_b = C_b_n_from_euler(o.profile.initial).transpose();
  while (sim.next(s, r)) {
    // THEN both accelerometers read -g rotated into the body: |f| = g, pointing up
    EXPECT_NEAR(s.acc_a.norm(), g, 1e-6);
    EXPECT_NEAR((s.acc_a - C_n_b * Vec3(0.0, 0.0, g)).norm(), 0.0, 1e-9);
    EXPECT_NEAR((s.acc_b - C_n_b * Vec3(0.0, 0.0, g)).norm(), 0.0, 1e-9);
    // AND the gyros read the Earth rate
    EXPECT_NEAR((s.gyro_a - C_n_b * earth::omega_ie_n(o.lat)).norm(), 0.0, 1e-15);
    EXPECT_NEAR(s.gyro_a.norm(), earth::kOmega, 1e-15);
    EXPECT_EQ(s.enc_a, 0.0);
  }
}

// ---- profiles ------------------------------------------------------------------------

TEST(SimProfiles, PaperAnglesFollowEquation10AndStayStillFor600s) {
  ProfileOptions po;  // paper, 600 s still, initial heading 0
  po.initial.heading = 0.25;
  const auto p = make_profile(po, 1);
  EXPECT_EQ(p->name(), "paper");
  for (double t : {0.0, 1.0, 123.4, 599.99, 600.0}) {
    const MotionState m = p->at(t);
    EXPECT_EQ(m.euler.heading, 0.25);
    EXPECT_EQ(m.euler.pitch, 0.0);
    EXPECT_EQ(m.euler.roll, 0.0);
    EXPECT_EQ(m.euler_rate.heading, 0.0);
    EXPECT_EQ(m.v_n, Vec3::Zero());
    EXPECT_EQ(m.v_n_dot, Vec3::Zero());
  }
  const double a = 15.0 * kDeg;
  const MotionState m = p->at(603.5);
  EXPECT_NEAR(m.euler.heading, 0.25 + a * std::sin(2.0 * kPi * 3.5 / 14.0), 1e-12);
  EXPECT_NEAR(m.euler.heading, 0.25 + a, 1e-12);  // sin(pi/2)
  EXPECT_NEAR(m.euler.pitch, a * std::sin(2.0 * kPi * 3.5 / 13.0), 1e-12);
  EXPECT_NEAR(m.euler.roll, a * std::sin(2.0 * kPi * 3.5 / 12.0), 1e-12);
  const double v = 30.0 / 3.6;
  EXPECT_NEAR(m.v_n.y(), v * std::sin(2.0 * kPi * 3.5 / 100.0), 1e-12);
  EXPECT_EQ(m.v_n.x(), 0.0);
  EXPECT_EQ(m.v_n.z(), 0.0);
  EXPECT_NEAR(p->at(625.0).v_n.y(), v, 1e-12);
  EXPECT_NEAR(p->at(700.0).v_n.y(), v, 0.0);
  EXPECT_EQ(p->at(700.0).v_n_dot, Vec3::Zero());
  const std::vector<double> b = p->breakpoints(3600.0);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0], 600.0);
  EXPECT_EQ(b[1], 625.0);
}

// The profile's rates are the derivatives of its angles and velocity.
void expect_consistent_derivatives(const MotionProfile& p, double t_end) {
  const std::vector<double> bps = p.breakpoints(t_end);
  const double h = 1e-5;
  // t = 0.37, 0.37 + 1.713, ... below t_end (an integer counter: no accumulated rounding).
  const double t0 = 0.37, dt = 1.713;
  for (int k = 0; t0 + k * dt < t_end; ++k) {
    const double t = t0 + k * dt;
    bool near_bp = false;
    for (double b : bps) near_bp = near_bp || std::abs(t - b) < 2.0 * h;
    if (near_bp) continue;
    const MotionState m = p.at(t), mp = p.at(t + h), mm = p.at(t - h);
    EXPECT_NEAR((mp.euler.heading - mm.euler.heading) / (2 * h), m.euler_rate.heading, 1e-7) << p.name() << " t " << t;
    EXPECT_NEAR((mp.euler.pitch - mm.euler.pitch) / (2 * h), m.euler_rate.pitch, 1e-7) << p.name() << " t " << t;
    EXPECT_NEAR((mp.euler.roll - mm.euler.roll) / (2 * h), m.euler_rate.roll, 1e-7) << p.name() << " t " << t;
    EXPECT_LT(((mp.v_n - mm.v_n) / (2 * h) - m.v_n_dot).norm(), 1e-6) << p.name() << " t " << t;
  }
}

TEST(SimProfiles, RatesAreTheDerivativesOfTheAnglesForEveryProfile) {
  for (const ProfileKind kind : {ProfileKind::kPaper, ProfileKind::kStill, ProfileKind::kTurns, ProfileKind::kRandom}) {
    ProfileOptions po;
    po.kind = kind;
    po.still_duration = 10.0;
    po.moving_speed = 5.0;
    po.turn_pause = 3.0;
    const auto p = make_profile(po, 5);
    EXPECT_EQ(p->name(), to_string(kind));
    expect_consistent_derivatives(*p, 400.0);
  }
}

TEST(SimProfiles, TurnsSwingTheHeadingBackAndForth) {
  ProfileOptions po;
  po.kind = ProfileKind::kTurns;
  po.still_duration = 10.0;
  po.turn_rate = 10.0 * kDeg;
  po.turn_duration = 18.0;
  const auto p = make_profile(po, 1);
  EXPECT_EQ(p->at(5.0).euler.heading, 0.0);
  EXPECT_NEAR(p->at(19.0).euler.heading, 90.0 * kDeg, 1e-12);
  EXPECT_NEAR(p->at(28.0).euler.heading, 180.0 * kDeg, 1e-12);
  EXPECT_NEAR(p->at(37.0).euler.heading, 90.0 * kDeg, 1e-12);
  EXPECT_NEAR(p->at(37.0).euler_rate.heading, -10.0 * kDeg, 1e-15);
  EXPECT_NEAR(p->at(46.0 + 9.0).euler.heading, 90.0 * kDeg, 1e-12);
}

TEST(SimProfiles, RandomProfileIsSeededAndStartsContinuously) {
  ProfileOptions po;
  po.kind = ProfileKind::kRandom;
  po.still_duration = 10.0;
  const auto a = make_profile(po, 3), b = make_profile(po, 3), c = make_profile(po, 4);
  EXPECT_EQ(a->at(77.7).euler.heading, b->at(77.7).euler.heading);
  EXPECT_NE(a->at(77.7).euler.heading, c->at(77.7).euler.heading);
  EXPECT_NEAR(a->at(10.0 + 1e-9).euler.pitch, 0.0, 1e-8);
  for (int k = 0; k * 0.77 < 2000.0; ++k) {  // t = 0, 0.77, 1.54, ... below 2000 s
    const double t = k * 0.77;
    EXPECT_LE(std::abs(a->at(t).euler.pitch), po.random_max_amplitude.y() + 1e-12);
    EXPECT_LE(std::abs(a->at(t).euler.heading), po.random_max_amplitude.x() + 1e-12);
  }
}

// ---- sampling convention: interval means, exact rates ---------------------------------

// Independent interval mean over (t0, t1] of f(t), composite midpoint rule with `n` pieces.
// (Midpoint rather than trapezoid: its nodes never sit on a rate step at a sub-interval
// boundary, so a step exactly there is integrated exactly.)
Vec3 midpoint_mean(double t0, double t1, int n, const std::function<Vec3(double)>& f) {
  Vec3 sum = Vec3::Zero();
  const double h = (t1 - t0) / n;
  for (int i = 0; i < n; ++i) sum += f(t0 + (i + 0.5) * h);
  return sum / n;
}

// omega_ib_b at t, from the profile's Euler rates and the Earth model, at position p.
Vec3 true_omega_ib_b(const MotionProfile& profile, const Position& p, double t) {
  const MotionState m = profile.at(t);
  const Mat3 C_n_b = C_b_n_from_euler(m.euler).transpose();
  return omega_nb_b_from_euler_rates(m.euler, m.euler_rate) +
         C_n_b * (earth::omega_ie_n(p.lat) + earth::omega_en_n(p.lat, p.h, m.v_n));
}

void expect_gyros_are_interval_means(SimOptions o, int max_rows_checked) {
  o.errors_enabled = false;
  RigSimulator sim(o);
  SyncedSample s;
  TruthRow r;
  TruthRates rates;
  double worst_a = 0.0, worst_b = 0.0;
  int rows = 0;
  while (sim.next(s, r, rates) && rows++ < max_rows_checked) {
    const Position p = rates.position;  // lat moves < 2e-8 rad per row: negligible here
    const double t0 = rates.t_begin, t1 = rates.t_end;
    const Vec3 w_mean = midpoint_mean(t0, t1, 200, [&](double t) { return true_omega_ib_b(sim.profile(), p, t); });
    const Vec3 ja = midpoint_mean(t0, t1, 200, [&](double t) {
      return Vec3(C_b_pA(o.table_a.angle(t)) *
                  (true_omega_ib_b(sim.profile(), p, t) + Vec3(0, o.table_a.rate_at(t), 0)));
    });
    const Vec3 jb = midpoint_mean(t0, t1, 200, [&](double t) {
      return Vec3(C_b_pB_tilde(o.table_b.angle(t)) *
                  (true_omega_ib_b(sim.profile(), p, t) + Vec3(o.table_b.rate_at(t), 0, 0)));
    });
    EXPECT_LT((rates.omega_ib_b_mean - w_mean).norm(), 1e-9) << "t " << t1;
    worst_a = std::max(worst_a, (s.gyro_a - ja).cwiseAbs().maxCoeff());
    worst_b = std::max(worst_b, (s.gyro_b - jb).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst_a, 1e-9);
  EXPECT_LT(worst_b, 1e-9);
}

TEST(SimSampling, ErrorFreeGyroIsTheTrueIntervalMeanRateTablesStopped) {
  // GIVEN the paper scenario with a short still period that ends INSIDE a sample interval
  // (2.0037 s: not on a quadrature sub-interval boundary either), ideal sensors and stopped tables
  SimOptions o;
  o.duration = 40.0;  // crosses the end of the speed ramp at 27.0037 s too
  o.profile.still_duration = 2.0037;
  o.table_a = stopped();
  o.table_b = stopped();
  // THEN IMU A's gyro is the interval mean of omega_ib_b to 1e-9 rad/s
  expect_gyros_are_interval_means(o, 4000);
}

TEST(SimSampling, ErrorFreeGyrosAreIntervalMeansWithTablesTurning) {
  SimOptions o;  // both tables on the default sine law, B shifted in phase
  o.duration = 8.0;
  o.profile.still_duration = 1.0037;
  o.table_b.phase = 0.7;
  expect_gyros_are_interval_means(o, 800);
  o.table_a.kind = Law::Kind::kConstantRate;
  o.table_a.rate = 2.0 * kPi;  // one turn per second
  o.rate_hz = 250.0;
  expect_gyros_are_interval_means(o, 2000);
}

TEST(SimSampling, RateStepInsideAnIntervalIsIntegratedExactly) {
  // turns: the heading rate steps between +r and -r every 18 s, not on a sample boundary
  SimOptions o;
  o.duration = 60.0;
  o.profile.kind = ProfileKind::kTurns;
  o.profile.still_duration = 3.0037;
  o.profile.moving_speed = 10.0;
  o.table_a = stopped();
  o.table_b = stopped();
  expect_gyros_are_interval_means(o, 6000);
}

TEST(SimSampling, QuadratureHasConverged) {
  // The default 2 sub-intervals agree with 16 to far below 1e-9 rad/s on the paper motion.
  SimOptions o = short_paper(15.0);
  o.errors_enabled = false;
  SimOptions fine = o;
  fine.quadrature_subintervals = 16;
  RigSimulator a(o), b(fine);
  SyncedSample sa, sb;
  TruthRow ra, rb;
  double worst_g = 0.0, worst_f = 0.0;
  while (a.next(sa, ra)) {
    ASSERT_TRUE(b.next(sb, rb));
    worst_g = std::max(worst_g, (sa.gyro_a - sb.gyro_a).cwiseAbs().maxCoeff());
    worst_g = std::max(worst_g, (sa.gyro_b - sb.gyro_b).cwiseAbs().maxCoeff());
    worst_f = std::max(worst_f, (sa.acc_b - sb.acc_b).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst_g, 1e-13);
  EXPECT_LT(worst_f, 1e-11);
}

TEST(SimSampling, RowTimesAndCount) {
  SimOptions o;
  o.duration = 3.0;
  o.rate_hz = 200.0;
  RigSimulator sim(o);
  EXPECT_EQ(sim.sample_count(), 600u);
  EXPECT_EQ(sim.rate_hz(), 200.0);
  SyncedSample s;
  TruthRow r;
  std::size_t k = 0;
  while (sim.next(s, r)) {
    ++k;
    EXPECT_EQ(s.t, static_cast<double>(k) / 200.0);
    EXPECT_EQ(r.t, s.t);
    EXPECT_EQ(s.temp_a, 25.0);
    EXPECT_EQ(s.temp_b, 25.0);
  }
  EXPECT_EQ(k, 600u);
  EXPECT_FALSE(sim.next(s, r));
}

TEST(SimSampling, TruthRowMatchesTheProfileAndTables) {
  SimOptions o = short_paper(10.0);
  RigSimulator sim(o);
  SyncedSample s;
  TruthRow r;
  while (sim.next(s, r)) {
    const MotionState m = sim.profile().at(r.t);
    EXPECT_NEAR(wrap_pi(r.euler.heading - m.euler.heading), 0.0, 1e-15);
    EXPECT_EQ(r.euler.pitch, m.euler.pitch);
    EXPECT_LT((r.q_b_n.toRotationMatrix() - C_b_n_from_euler(m.euler)).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_EQ(r.phi_a, o.table_a.angle(r.t));
    EXPECT_EQ(r.phi_b, o.table_b.angle(r.t));
    ASSERT_TRUE(r.v_n.has_value());
    EXPECT_EQ(*r.v_n, m.v_n);
  }
}

// ---- error statistics ----------------------------------------------------------------

// Noise only: no constant errors, no bias walk, still base, stopped tables.
SimOptions noise_only() {
  SimOptions o;
  o.profile.kind = ProfileKind::kStill;
  o.error_sigmas = ImuErrorSigmas{0.0, 0.0, 0.0, 0.0};
  o.delta_sigma = 0.0;
  o.theta = 0.0;
  o.table_a = stopped();
  o.table_b = stopped();
  return o;
}

void expect_noise_sigma(const SimOptions& o, const Vec3& gyro_a_expected, const Vec3& acc_b_expected) {
  RigSimulator sim(o);
  SyncedSample s;
  TruthRow r;
  TruthRates rates;
  Stats g[3], f[3];
  while (sim.next(s, r, rates)) {
    const Vec3 dg = s.gyro_a - rates.gyro_a_clean;
    const Vec3 df = s.acc_b - rates.acc_b_clean;
    for (int i = 0; i < 3; ++i) {
      g[i].add(dg[i]);
      f[i].add(df[i]);
    }
  }
  // 20 000 samples: the sigma estimate has a relative sd of 0.5 %; allow 3 %.
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(g[i].sigma() / gyro_a_expected[i], 1.0, 0.03) << "gyro axis " << i;
    EXPECT_NEAR(f[i].sigma() / acc_b_expected[i], 1.0, 0.03) << "accel axis " << i;
    EXPECT_NEAR(g[i].mean(), 0.0, 5.0 * gyro_a_expected[i] / std::sqrt(g[i].n));
  }
}

TEST(SimErrors, WhiteNoiseSigmaMatchesTheOptionsPerAxis) {
  SimOptions o = noise_only();
  o.duration = 200.0;  // 20 000 samples at 100 Hz
  o.gyro_noise_a = Vec3(0.01, 0.033, 0.08) * kDeg;
  expect_noise_sigma(o, o.gyro_noise_a, o.accel_noise_b);
}

TEST(SimErrors, WhiteNoiseScalesWithTheSquareRootOfTheRate) {
  SimOptions o = noise_only();
  o.rate_hz = 400.0;
  o.duration = 50.0;  // 20 000 samples
  expect_noise_sigma(o, 2.0 * o.gyro_noise_a, 2.0 * o.accel_noise_b);
}

TEST(SimErrors, BiasRandomWalkIncrementsHaveVarianceThetaSquaredDt) {
  SimOptions o = noise_only();
  o.theta = 6e-4 * kDeg;
  o.duration = 200.0;
  o.error_sigmas.gyro_bias = 0.01 * kDeg;
  RigSimulator sim(o);
  SyncedSample s;
  TruthRow r;
  TruthRates rates;
  Vec3 prev_a = sim.imu_a_errors().gyro_bias0, prev_b = sim.imu_b_errors().gyro_bias0;
  EXPECT_NE(prev_a, Vec3::Zero());
  Stats inc, bridge;
  while (sim.next(s, r, rates)) {
    for (int i = 0; i < 3; ++i) {
      inc.add(r.bias_a[i] - prev_a[i]);
      inc.add(r.bias_b[i] - prev_b[i]);
      bridge.add(rates.bias_a_mean[i] - 0.5 * (r.bias_a[i] + prev_a[i]));
    }
    prev_a = r.bias_a;
    prev_b = r.bias_b;
  }
  const double dt = 0.01;
  // 120 000 increments: relative sd of the variance 0.4 %; allow 2 %.
  EXPECT_NEAR(inc.sigma() * inc.sigma() / (o.theta * o.theta * dt), 1.0, 0.02);
  EXPECT_NEAR(bridge.sigma() * bridge.sigma() / (o.theta * o.theta * dt / 12.0), 1.0, 0.03);
  // The bias in the gyro row is the interval mean of the walk.
  EXPECT_NEAR(sim.constants().theta, o.theta, 0.0);
}

TEST(SimErrors, EncoderReadingsAreQuantisedAndWithinNoiseOfTruth) {
  SimOptions o = noise_only();
  o.duration = 200.0;
  o.table_a = Law{};  // sine, default
  o.table_b = Law{};
  o.table_b.phase = 1.0;
  RigSimulator sim(o);
  SyncedSample s;
  TruthRow r;
  const double q = 2.0 * kPi / 10000.0;
  Stats res;
  while (sim.next(s, r)) {
    for (const auto& [enc, phi] : {std::pair{s.enc_a, r.phi_a}, std::pair{s.enc_b, r.phi_b}}) {
      const double counts = enc / q;
      EXPECT_NEAR(counts, std::round(counts), 1e-9);
      EXPECT_LT(std::abs(enc - phi), 5.5 * o.encoder_noise + 0.5 * q);
      res.add(enc - phi);
    }
  }
  // noise 0.036 deg plus quantisation 0.036 deg: sd sqrt(sigma^2 + q^2 / 12).
  EXPECT_NEAR(res.sigma() / std::hypot(o.encoder_noise, q / std::sqrt(12.0)), 1.0, 0.03);
  EXPECT_NEAR(res.mean(), 0.0, 5.0 * res.sigma() / std::sqrt(res.n));
}

TEST(SimErrors, EncoderHarmonicsAreAddedToTheTrueAngle) {
  SimOptions o = noise_only();
  o.duration = 20.0;
  o.encoder_noise = 0.0;
  o.encoder_resolution = 0.0;
  o.table_a = Law{};
  o.encoder_harmonics_a = {EncoderHarmonic{1, 0.2 * kDeg, -0.1 * kDeg}, EncoderHarmonic{2, 0.0, 0.05 * kDeg}};
  RigSimulator sim(o);
  SyncedSample s;
  TruthRow r;
  while (sim.next(s, r)) {
    const double phi = r.phi_a;
    const double expected =
        phi + 0.2 * kDeg * std::cos(phi) - 0.1 * kDeg * std::sin(phi) + 0.05 * kDeg * std::sin(2 * phi);
    EXPECT_NEAR(s.enc_a, expected, 1e-15);
    EXPECT_EQ(s.enc_b, r.phi_b);
  }
}

TEST(SimErrors, ConstantErrorDrawsHaveTheTable1Sigmas) {
  Stats bias, mis, scale, acc, delta;
  for (std::uint64_t seed = 1; seed <= 400; ++seed) {
    SimOptions o;
    o.seed = seed;
    o.duration = 0.01;
    RigSimulator sim(o);
    for (const ImuErrors* e : {&sim.imu_a_errors(), &sim.imu_b_errors()}) {
      for (int i = 0; i < 3; ++i) {
        bias.add(e->gyro_bias0[i]);
        scale.add(e->scale[i]);
        acc.add(e->accel_bias[i]);
      }
      const Misalignment& m = e->misalignment;
      for (double a : {m.x_y, m.x_z, m.y_x, m.y_z, m.z_x, m.z_y}) mis.add(a);
    }
    delta.add(sim.delta());
    EXPECT_LT((sim.constants().C_a - filter_C_from_forward(sim.imu_a_errors().forward())).norm(), 1e-15);
    EXPECT_EQ(sim.constants().forward_b, sim.imu_b_errors().forward());
    EXPECT_EQ(sim.constants().acc_bias_b, sim.imu_b_errors().accel_bias);
  }
  // 2400 / 4800 / 400 draws: relative sd of sigma 1.4 % / 1 % / 3.5 %.
  EXPECT_NEAR(bias.sigma() / (0.01 * kDeg), 1.0, 0.06);
  EXPECT_NEAR(mis.sigma() / (1.0 * kDeg), 1.0, 0.05);
  EXPECT_NEAR(scale.sigma() / 0.002, 1.0, 0.06);
  EXPECT_NEAR(acc.sigma() / 0.05, 1.0, 0.06);
  EXPECT_NEAR(delta.sigma() / (1.0 * kDeg), 1.0, 0.15);
}

TEST(SimErrors, DisabledErrorsGiveIdealSensorsAndExplicitErrorsAreUsed) {
  SimOptions o;
  o.duration = 0.1;
  o.errors_enabled = false;
  RigSimulator ideal(o);
  EXPECT_EQ(ideal.constants().C_a, Mat3::Zero());
  EXPECT_EQ(ideal.constants().forward_b, Mat3::Identity());
  EXPECT_EQ(ideal.constants().delta, 0.0);
  EXPECT_EQ(ideal.constants().theta, 0.0);

  SimOptions p;
  p.duration = 0.1;
  ImuErrors e;
  e.scale = Vec3(1e-3, -2e-3, 3e-3);
  e.misalignment.x_z = 0.01;
  e.gyro_bias0 = Vec3(1e-4, 0.0, 0.0);
  p.imu_a_errors = e;
  p.delta = 0.02;
  RigSimulator given(p);
  EXPECT_EQ(given.constants().forward_a, gyro_forward_matrix(e.scale, e.misalignment));
  EXPECT_EQ(given.constants().delta, 0.02);
  EXPECT_EQ(given.imu_a_errors().gyro_bias0, e.gyro_bias0);
}

TEST(SimErrors, ConstantErrorsEnterAsEquation1) {
  // GIVEN explicit errors and no noise: the gyro reading is M_A C_b_pA (omega + phi_dot) + eps
  SimOptions o = noise_only();
  o.duration = 5.0;
  o.gyro_noise_a.setZero();
  o.gyro_noise_b.setZero();
  o.table_a = Law{};
  o.table_b = Law{};
  ImuErrors e;
  e.scale = Vec3(2e-3, -1e-3, 5e-4);
  e.misalignment = Misalignment{0.01, -0.02, 0.005, 0.0, 0.015, -0.01};
  e.gyro_bias0 = Vec3(1e-4, -2e-4, 3e-4);
  o.imu_a_errors = e;
  o.imu_b_errors = e;
  o.delta = 0.02;
  RigSimulator sim(o);
  SyncedSample s;
  TruthRow r;
  TruthRates rates;
  while (sim.next(s, r, rates)) {
    // Tables move: compare with the eq. (1) reading at the interval's midpoint (the mean
    // differs from it by O(dt^2) of the table motion: < 2e-5 rad/s here).
    const double tm = 0.5 * (rates.t_begin + rates.t_end);
    const Vec3 w = rates.omega_ib_b_mean;
    const Vec3 ja = gyro_a_reading(w, o.table_a.angle(tm), o.table_a.rate_at(tm), e.forward(), e.gyro_bias0);
    const Vec3 jb = gyro_b_reading(w, o.table_b.angle(tm), o.table_b.rate_at(tm), 0.02, e.forward(), e.gyro_bias0);
    EXPECT_LT((s.gyro_a - ja).norm(), 2e-5);
    EXPECT_LT((s.gyro_b - jb).norm(), 2e-5);
  }
}

// ---- validation ----------------------------------------------------------------------

void expect_invalid(const SimOptions& o, const std::string& field) {
  try {
    RigSimulator sim(o);
    ADD_FAILURE() << "no exception for " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(SimOptionsValidation, BadFieldsThrowNamingTheField) {
  SimOptions o;
  o.rate_hz = 50.0;
  expect_invalid(o, "rate_hz");
  o = SimOptions{};
  o.rate_hz = 2000.0;
  expect_invalid(o, "rate_hz");
  o = SimOptions{};
  o.duration = -1.0;
  expect_invalid(o, "duration");
  o = SimOptions{};
  o.quadrature_subintervals = 0;
  expect_invalid(o, "quadrature_subintervals");
  o = SimOptions{};
  o.table_b.period = 0.0;
  expect_invalid(o, "table_b.period");
  o = SimOptions{};
  o.gyro_noise_b = Vec3(0.0, -1.0, 0.0);
  expect_invalid(o, "gyro_noise_b");
  o = SimOptions{};
  o.profile.turn_duration = 0.0;
  expect_invalid(o, "profile.turn_duration");
  o = SimOptions{};
  o.encoder_harmonics_b = {EncoderHarmonic{0, 1e-3, 0.0}};
  expect_invalid(o, "encoder_harmonics_b");
  o = SimOptions{};
  o.lat = 1.6;
  expect_invalid(o, "lat");
}

}  // namespace
}  // namespace twinspin::sim

namespace twinspin::sim {
namespace {

TEST(SimTemperature, RampAddsTheCoefficientTimesTheRiseToTheBias) {
  // GIVEN a still run with no bias random walk, a 20 degC/h ramp and 30 deg/h/degC on IMU A's z
  SimOptions o;
  o.duration = 360.0;
  o.profile.kind = ProfileKind::kStill;
  o.theta = 0.0;
  o.temperature_rate = 20.0 / 3600.0;
  o.gyro_temp_coeff_a = Vec3(0.0, 0.0, 30.0 * kDph);
  RigSimulator rig(o);
  SyncedSample s;
  TruthRow t, first;
  bool have_first = false;
  while (rig.next(s, t)) {
    if (!have_first) first = t;
    have_first = true;
  }
  // THEN the temperature rose by 2 degC and IMU A's z bias by 60 deg/h; the others did not move
  EXPECT_NEAR(s.temp_a, 25.0 + 2.0, 1e-9);
  const Vec3 d_a = t.bias_a - first.bias_a;
  EXPECT_NEAR(d_a.z() / (kDph), 60.0 * (360.0 - 0.01) / 360.0, 1e-6);
  EXPECT_NEAR(d_a.x(), 0.0, 1e-15);
  EXPECT_NEAR((t.bias_b - first.bias_b).norm(), 0.0, 1e-15);
}

}  // namespace
}  // namespace twinspin::sim
