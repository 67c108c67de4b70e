// The real-rig errors of the simulator (MODEL.md §11): gyro g-sensitivity, the time offset
// of IMU B, the tables' micro-step ripple; their options, presets and truth constants.
// Every test is seeded and deterministic.
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fusion/earth.h"
#include "fusion/frames.h"
#include "fusion/truth_model.h"
#include "sensors/csv/truth_yaml.h"
#include "sensors/sim/rig_simulator.h"
#include "sensors/sim/sim_options.h"
#include "tests/support/tool_runner.h"

namespace twinspin::sim {
namespace {

constexpr double kPi = std::numbers::pi;
using Law = motor::ModulationLaw;

struct Row {
  SyncedSample s;
  TruthRow truth;
  TruthRates rates;
};

std::vector<Row> run_rows(const SimOptions& o) {
  RigSimulator sim(o);
  std::vector<Row> rows;
  Row r;
  while (sim.next(r.s, r.truth, r.rates)) rows.push_back(r);
  return rows;
}

SimOptions short_paper(double duration = 12.0) {
  SimOptions o;
  o.duration = duration;
  o.profile.still_duration = 5.0037;  // still, then the paper motion, the start inside a row
  return o;
}

// Composite Simpson mean of f over [a, b] with n (even) intervals: an independent rule
// (the simulator uses Gauss-Legendre).
Vec3 simpson_mean(double a, double b, int n, const std::function<Vec3(double)>& f) {
  const double h = (b - a) / n;
  Vec3 sum = f(a) + f(b);
  for (int i = 1; i < n; ++i) sum += (i % 2 == 1 ? 4.0 : 2.0) * f(a + i * h);
  return sum * (h / 3.0) / (b - a);
}

// A still vehicle at latitude lat, level, heading 0: omega_ib_b and f_ib_b (body = ENU).
Vec3 still_omega(double lat) { return earth::omega_ie_n(lat); }
Vec3 still_force(double lat) { return -earth::gravity_n(lat, 0.0); }

// Ideal sensors on a still vehicle, both tables on their sine laws with a ripple of
// 0.05 deg at 40 Hz.
SimOptions still_ideal_with_ripple(double duration) {
  SimOptions o;
  o.duration = duration;
  o.profile.still_duration = 10.0;
  o.errors_enabled = false;
  o.table_ripple_amplitude = 0.05 * kDeg;
  o.table_ripple_frequency = 40.0;
  return o;
}

double max_abs(const Vec3& v) { return v.cwiseAbs().maxCoeff(); }

// ---- defaults ------------------------------------------------------------------------

// FNV-1a 64 of a file's bytes.
std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

class SimRigErrorsTool : public testing::ToolTest {};

TEST_F(SimRigErrorsTool, DefaultOutputIsByteIdenticalToTheSimulatorWithoutTheRigErrors) {
#if !defined(__x86_64__) || defined(__AVX__) || defined(__FMA__)
  // The hashes are of the baseline x86-64 build's bytes; vector instructions of another
  // width, or fused multiply-adds, round differently (TWINSPIN_NATIVE, other architectures).
  GTEST_SKIP() << "the golden hashes are of the baseline x86-64 build (SSE2, no FMA)";
#endif
  require_tool("twinspin-sim");
  // GIVEN the files twinspin-sim wrote before the real-rig errors existed (hashes taken
  // with that build, Debian 12 x86-64): the paper scenario, and turns with table B at a
  // constant rate at 250 Hz
  struct Golden {
    std::string args;
    std::uint64_t samples, truth, yaml;
  };
  const std::vector<Golden> golden = {
      {"--duration 20 --still-duration 5 --seed 1", 0xbf214e00fc37c0a7ULL, 0x23be8ac2f829e698ULL,
       0x8cedfb3fa81e75f2ULL},
      {"--duration 20 --still-duration 5 --seed 4 --scenario turns --speed 3 --table-b constant --rate 250",
       0x46b8401bda6d40e5ULL, 0x5923f7c263651b83ULL, 0x2ba62a614057d24eULL},
  };
  for (const std::string& rig : {std::string(), std::string(" --rig paper")}) {
    for (const Golden& g : golden) {
      // WHEN the simulator runs them now without the new options (or with the paper preset)
      std::string out, err;
      ASSERT_EQ(run("twinspin-sim", g.args + rig + " -o " + path("g"), out, err), 0) << err;
      // THEN every byte of the three files is as before
      EXPECT_EQ(fnv1a(testing::slurp(path("g.samples.csv"))), g.samples) << g.args << rig;
      EXPECT_EQ(fnv1a(testing::slurp(path("g.truth.csv"))), g.truth) << g.args << rig;
      EXPECT_EQ(fnv1a(testing::slurp(path("g.truth.yaml"))), g.yaml) << g.args << rig;
    }
  }
}

TEST_F(SimRigErrorsTool, BadOptionsExitTwoNamingTheOption) {
  require_tool("twinspin-sim");
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"--gyro-g-sensitivity-dpsg -0.1", "--gyro-g-sensitivity-dpsg"},
      {"--gyro-g-sensitivity-dpsg x", "--gyro-g-sensitivity-dpsg"},
      {"--time-offset-b-ms 2000", "--time-offset-b-ms"},
      {"--time-offset-b-drift-ppm 500 --duration 3600", "--time-offset-b-drift-ppm"},
      {"--table-ripple-deg 1.5", "--table-ripple-deg"},
      {"--table-ripple-hz 0", "--table-ripple-hz"},
      {"--table-ripple-hz 900", "--table-ripple-hz"},
      {"--rig lab", "--rig"},
  };
  for (const auto& [args, option] : bad) {
    std::string out, err;
    const std::string duration = args.find("--duration") == std::string::npos ? " --duration 1" : "";
    EXPECT_EQ(run("twinspin-sim", args + duration + " -o " + path("bad"), out, err), 2) << args;
    EXPECT_NE(err.find(option), std::string::npos) << args << ": " << err;
  }
}

TEST_F(SimRigErrorsTool, RealisticPresetWritesTheTruthConstants) {
  require_tool("twinspin-sim");
  std::string out, err;
  ASSERT_EQ(run("twinspin-sim", "--rig realistic --duration 1 --seed 9 -o " + path("r"), out, err), 0) << err;
  const TruthConstants c = csv::read_truth_yaml(path("r.truth.yaml"));
  ASSERT_TRUE(c.gs_a && c.gs_b && c.tau_b);
  EXPECT_EQ(*c.tau_b, 2e-3);
  EXPECT_EQ(c.tau_b_drift, 0.0);
  // The same seed in process gives the same matrices, bit for bit (written and read exactly).
  SimOptions o;
  o.seed = 9;
  o.duration = 1.0;
  apply_rig_preset(o, RigPreset::kRealistic);
  const RigSimulator sim(o);
  EXPECT_EQ(*c.gs_a, sim.g_sensitivity_a());
  EXPECT_EQ(*c.gs_b, sim.g_sensitivity_b());
  EXPECT_NE(out.find("table ripple 0.01 deg at 40 Hz"), std::string::npos) << out;
}

TEST(SimRigErrors, PaperPresetIsTheThesisModelAndRealisticHasTheStatedValues) {
  SimOptions o;
  apply_rig_preset(o, RigPreset::kRealistic);
  EXPECT_DOUBLE_EQ(o.gyro_g_sensitivity_sigma, 0.05 * kDeg / 9.80665);
  EXPECT_EQ(o.time_offset_b, 2e-3);
  EXPECT_DOUBLE_EQ(o.table_ripple_amplitude, 0.01 * kDeg);
  EXPECT_EQ(o.table_ripple_frequency, 40.0);
  apply_rig_preset(o, RigPreset::kPaper);
  EXPECT_EQ(o.gyro_g_sensitivity_sigma, 0.0);
  EXPECT_EQ(o.time_offset_b, 0.0);
  EXPECT_EQ(o.time_offset_b_drift, 0.0);
  EXPECT_EQ(o.table_ripple_amplitude, 0.0);
  EXPECT_EQ(rig_preset_from_string("realistic"), RigPreset::kRealistic);
  EXPECT_EQ(rig_preset_from_string("paper"), RigPreset::kPaper);
  EXPECT_FALSE(rig_preset_from_string("Realistic"));
  // Off: no truth constants for them.
  const RigSimulator sim(short_paper(1.0));
  EXPECT_FALSE(sim.constants().gs_a || sim.constants().gs_b || sim.constants().tau_b);
}

// ---- g-sensitivity -------------------------------------------------------------------

TEST(SimRigErrors, GSensitivityAddsGTimesTheSpecificForceAndNothingElse) {
  // GIVEN the paper run (errors on: noise, bias walk, Table 1 errors; still, then moving),
  // and the same run with G drawn at 0.05 deg/s/g
  const SimOptions o = short_paper();
  SimOptions g = o;
  g.gyro_g_sensitivity_sigma = 0.05 * kDpsPerG;
  const RigSimulator sim_g(g);
  const Mat3& G_a = sim_g.g_sensitivity_a();
  const Mat3& G_b = sim_g.g_sensitivity_b();
  ASSERT_GT(max_abs(G_a.rowwise().norm()), 1e-5);
  const auto plain = run_rows(o), with_g = run_rows(g);
  ASSERT_EQ(plain.size(), with_g.size());
  double worst_a = 0.0, worst_b = 0.0, largest = 0.0;
  for (std::size_t k = 0; k < plain.size(); ++k) {
    const Row &p = plain[k], &q = with_g[k];
    // THEN each gyro row differs by exactly G times the interval-mean specific force in that
    // IMU's frame (the accelerometer's clean reading less its bias), to float rounding
    const Vec3 f_a = p.rates.acc_a_clean - sim_g.imu_a_errors().accel_bias;
    const Vec3 f_b = p.rates.acc_b_clean - sim_g.imu_b_errors().accel_bias;
    worst_a = std::max(worst_a, max_abs(q.s.gyro_a - p.s.gyro_a - G_a * f_a));
    worst_b = std::max(worst_b, max_abs(q.s.gyro_b - p.s.gyro_b - G_b * f_b));
    largest = std::max(largest, max_abs(G_a * f_a));
    // AND everything else is bit-identical
    ASSERT_EQ(p.s.acc_a, q.s.acc_a);
    ASSERT_EQ(p.s.acc_b, q.s.acc_b);
    ASSERT_EQ(p.s.enc_a, q.s.enc_a);
    ASSERT_EQ(p.s.enc_b, q.s.enc_b);
    ASSERT_EQ(p.truth.bias_a, q.truth.bias_a);
    ASSERT_EQ(p.truth.phi_b, q.truth.phi_b);
  }
  EXPECT_GT(largest, 1e-4);  // rad/s: the effect is there (0.05 deg/s/g * 1 g ~ 9e-4 rad/s)
  EXPECT_LT(worst_a, 1e-15);
  EXPECT_LT(worst_b, 1e-15);
  // AND the Table 1 draws are unchanged
  const RigSimulator sim_o(o);
  EXPECT_EQ(sim_o.constants().C_a, sim_g.constants().C_a);
  EXPECT_EQ(sim_o.delta(), sim_g.delta());
  ASSERT_TRUE(sim_g.constants().gs_a);
  EXPECT_EQ(*sim_g.constants().gs_a, G_a);
}

TEST(SimRigErrors, GSensitivityOfAStillVehicleIsGTimesRotatedGravity) {
  // GIVEN ideal sensors on a still level vehicle, tables turning, and an explicit G_A
  SimOptions o = short_paper(4.0);
  o.errors_enabled = false;
  SimOptions g = o;
  Mat3 G;
  G << 1, 2, 3, -4, 5, -6, 7, -8, 9;
  G *= 1e-5;
  g.gyro_g_sensitivity_a = G;
  const auto plain = run_rows(o), with_g = run_rows(g);
  double worst = 0.0;
  for (std::size_t k = 0; k < plain.size(); ++k) {
    const Row& p = plain[k];
    // THEN the difference is G_A times the mean of C_b_pA(phi(t)) f_b, integrated here
    // independently (Simpson) from the table law
    const Vec3 f = simpson_mean(p.rates.t_begin, p.rates.t_end, 200,
                                [&](double t) { return Vec3(C_b_pA(o.table_a.angle(t)) * still_force(o.lat)); });
    worst = std::max(worst, max_abs(with_g[k].s.gyro_a - p.s.gyro_a - G * f));
    EXPECT_EQ(with_g[k].s.gyro_b, p.s.gyro_b);  // G_B not set: zero
  }
  EXPECT_LT(worst, 1e-15);
}

TEST(SimRigErrors, GSensitivityEntriesAreDrawnWithTheGivenSigma) {
  // 18 entries per seed over 300 seeds: the sample sigma within 6 % (5400 draws: 1 % se),
  // the mean within 4 standard errors.
  double sum = 0.0, sum2 = 0.0, n = 0.0;
  const double sigma = 0.02 * kDpsPerG;
  for (std::uint64_t seed = 1; seed <= 300; ++seed) {
    SimOptions o = short_paper(0.01);
    o.seed = seed;
    o.gyro_g_sensitivity_sigma = sigma;
    const RigSimulator sim(o);
    for (const Mat3* m : {&sim.g_sensitivity_a(), &sim.g_sensitivity_b()}) {
      for (int i = 0; i < 9; ++i) {
        sum += m->data()[i];
        sum2 += m->data()[i] * m->data()[i];
        n += 1.0;
      }
    }
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(sd / sigma, 1.0, 0.06);
  EXPECT_LT(std::abs(mean), 4.0 * sigma / std::sqrt(n));
}

// ---- time offset of IMU B -------------------------------------------------------------

TEST(SimRigErrors, HalfARowOffsetGivesTheMeanOfTwoRowsAtTwiceTheRate) {
  // GIVEN ideal sensors, the paper scenario (its start inside a row), tables turning, and
  // IMU B half a row late at 100 Hz; and the same without the offset at 200 Hz
  SimOptions o = short_paper();
  o.errors_enabled = false;
  SimOptions shifted = o;
  shifted.time_offset_b = 0.5 / o.rate_hz;
  SimOptions fine = o;
  fine.rate_hz = 2.0 * o.rate_hz;
  const auto base = run_rows(o), late = run_rows(shifted), twice = run_rows(fine);
  ASSERT_EQ(twice.size(), 2 * late.size());
  double worst_g = 0.0, worst_f = 0.0;
  for (std::size_t k = 0; k + 1 < late.size(); ++k) {
    // THEN row k (over (t_{k-1}, t_k]) of IMU B carries the mean over (t_{k-1} + dt/2,
    // t_k + dt/2]: rows 2k+1 and 2k+2 (0-based) of the 200 Hz run
    const Row &a = twice[2 * k + 1], &b = twice[2 * k + 2];
    worst_g = std::max(worst_g, max_abs(late[k].s.gyro_b - 0.5 * (a.s.gyro_b + b.s.gyro_b)));
    worst_f = std::max(worst_f, max_abs(late[k].s.acc_b - 0.5 * (a.s.acc_b + b.s.acc_b)));
    // AND IMU A, the encoders and the truth are those of the run without the offset
    ASSERT_EQ(late[k].s.gyro_a, base[k].s.gyro_a);
    ASSERT_EQ(late[k].s.acc_a, base[k].s.acc_a);
    ASSERT_EQ(late[k].s.enc_b, base[k].s.enc_b);
    ASSERT_EQ(late[k].truth.phi_b, base[k].truth.phi_b);
  }
  EXPECT_LT(worst_g, 1e-12);  // rad/s; the offset itself moves B's rows by up to ~1e-3 rad/s
  EXPECT_LT(worst_f, 1e-10);  // m/s^2
  // (the offset matters: B's rows differ from the unshifted run by much more)
  double moved = 0.0;
  for (std::size_t k = 0; k < late.size(); ++k) moved = std::max(moved, max_abs(late[k].s.gyro_b - base[k].s.gyro_b));
  EXPECT_GT(moved, 1e-4);
}

TEST(SimRigErrors, DriftingOffsetIsTheMeanOverTheShiftedIntervalComputedIndependently) {
  // GIVEN ideal sensors on a still vehicle, tables turning with ripple, IMU B 3.7 ms late
  // with a drift of 200 ppm
  SimOptions o = still_ideal_with_ripple(4.0);
  o.table_b.phase = 0.4;
  o.time_offset_b = 3.7e-3;
  o.time_offset_b_drift = 200e-6;
  const double a = o.table_ripple_amplitude, w = 2.0 * kPi * o.table_ripple_frequency;
  auto phi_b = [&](double t) { return o.table_b.angle(t) + a * std::sin(w * t + 0.5 * kPi); };
  auto phi_b_dot = [&](double t) { return o.table_b.rate_at(t) + a * w * std::cos(w * t + 0.5 * kPi); };
  const auto rows = run_rows(o);
  double worst_g = 0.0, worst_f = 0.0;
  for (const Row& r : rows) {
    // THEN the interval is (t_{k-1} + tau(t_{k-1}), t_k + tau(t_k)], tau(t) = 3.7 ms + 200e-6 t
    const double t0 = r.rates.t_begin + 3.7e-3 + 200e-6 * r.rates.t_begin;
    const double t1 = r.rates.t_end + 3.7e-3 + 200e-6 * r.rates.t_end;
    ASSERT_NEAR(r.rates.t_begin_b, t0, 1e-15);
    ASSERT_NEAR(r.rates.t_end_b, t1, 1e-15);
    // AND IMU B's row is eq. (1)'s mean over it (delta = 0, M_B = E with ideal sensors)
    const Vec3 jb = simpson_mean(t0, t1, 2000, [&](double t) {
      return Vec3(C_b_pB_tilde(phi_b(t)) * (still_omega(o.lat) + Vec3(phi_b_dot(t), 0, 0)));
    });
    const Vec3 fb =
        simpson_mean(t0, t1, 2000, [&](double t) { return Vec3(C_b_pB_tilde(phi_b(t)) * still_force(o.lat)); });
    worst_g = std::max(worst_g, max_abs(r.s.gyro_b - jb));
    worst_f = std::max(worst_f, max_abs(r.s.acc_b - fb));
  }
  EXPECT_LT(worst_g, 1e-12);
  EXPECT_LT(worst_f, 1e-11);
}

// ---- table ripple ----------------------------------------------------------------------

TEST(SimRigErrors, RippleIsInTheTrueAngleTheEncoderAndTheGyros) {
  // GIVEN ideal sensors (no encoder noise or quantisation), a still vehicle and a ripple
  // of 0.05 deg at 40 Hz on both tables
  const SimOptions o = still_ideal_with_ripple(3.0);
  const double a = o.table_ripple_amplitude, w = 2.0 * kPi * o.table_ripple_frequency;
  auto phi_a = [&](double t) { return o.table_a.angle(t) + a * std::sin(w * t); };
  auto phi_a_dot = [&](double t) { return o.table_a.rate_at(t) + a * w * std::cos(w * t); };
  const auto rows = run_rows(o);
  double worst_g = 0.0, worst_phi = 0.0, worst_rate = 0.0;
  for (const Row& r : rows) {
    const double t = r.truth.t;
    // THEN the true angle, its rate and the encoder carry the ripple (B a quarter period later)
    worst_phi = std::max(worst_phi, std::abs(r.truth.phi_a - phi_a(t)));
    worst_phi = std::max(worst_phi, std::abs(r.truth.phi_b - o.table_b.angle(t) - a * std::cos(w * t)));
    worst_rate = std::max(worst_rate, std::abs(r.rates.phi_a_dot - phi_a_dot(t)));
    EXPECT_EQ(r.s.enc_a, r.truth.phi_a);
    // AND IMU A's gyro is the interval mean of C_b_pA(phi) (omega + phi_dot), Simpson here
    const Vec3 ja = simpson_mean(r.rates.t_begin, r.rates.t_end, 2000, [&](double tt) {
      return Vec3(C_b_pA(phi_a(tt)) * (still_omega(o.lat) + Vec3(0, phi_a_dot(tt), 0)));
    });
    worst_g = std::max(worst_g, max_abs(r.s.gyro_a - ja));
  }
  EXPECT_LT(worst_phi, 1e-15);
  EXPECT_LT(worst_rate, 1e-14);
  EXPECT_LT(worst_g, 1e-12);
}

TEST(SimRigErrors, NoRippleOnAStoppedLawAndTheAngleStaysContinuousAtALawChange) {
  SimOptions o;
  o.duration = 2.0;
  o.errors_enabled = false;
  o.table_a.kind = Law::Kind::kStopped;
  o.table_ripple_amplitude = 0.05 * kDeg;
  RigSimulator sim(o);
  SyncedSample s;
  TruthRow r;
  TruthRates rates;
  for (int k = 0; k < 50; ++k) {
    ASSERT_TRUE(sim.next(s, r, rates));
    EXPECT_EQ(r.phi_a, 0.0);
  }
  // A change to a constant rate: the angle continues from where it was (ripple included).
  const double before = r.phi_b;
  Law constant;
  constant.kind = Law::Kind::kConstantRate;
  constant.rate = 0.5;
  sim.set_table_laws(constant, constant);
  ASSERT_TRUE(sim.next(s, r, rates));
  const double step = 0.5 / o.rate_hz, ripple_step = o.table_ripple_amplitude * 2.0 * kPi * 40.0 / o.rate_hz;
  EXPECT_LT(std::abs(r.phi_b - before), step + ripple_step);
  EXPECT_GT(std::abs(r.phi_a), 0.0);
}

// ---- options and truth constants -------------------------------------------------------

TEST(SimRigErrors, BadOptionsThrowNamingTheField) {
  auto expect_field = [](const std::function<void(SimOptions&)>& change, const std::string& field) {
    SimOptions o;
    change(o);
    try {
      validate(o);
      ADD_FAILURE() << "no error for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind(field + ":", 0), 0u) << e.what();
    }
  };
  expect_field([](SimOptions& o) { o.gyro_g_sensitivity_sigma = -1e-6; }, "gyro_g_sensitivity_sigma");
  expect_field([](SimOptions& o) { o.gyro_g_sensitivity_sigma = 11.0 * kDpsPerG; }, "gyro_g_sensitivity_sigma");
  expect_field([](SimOptions& o) { o.gyro_g_sensitivity_a = Mat3::Constant(NAN); }, "gyro_g_sensitivity_a");
  expect_field([](SimOptions& o) { o.time_offset_b = 1.5; }, "time_offset_b");
  expect_field([](SimOptions& o) { o.time_offset_b_drift = 5e-4; }, "time_offset_b");  // 1.8 s after 1 h
  expect_field([](SimOptions& o) { o.time_offset_b_drift = 2e-3; }, "time_offset_b_drift");
  expect_field([](SimOptions& o) { o.time_offset_b = NAN; }, "time_offset_b");
  expect_field([](SimOptions& o) { o.table_ripple_amplitude = 2.0 * kDeg; }, "table_ripple_amplitude");
  expect_field([](SimOptions& o) { o.table_ripple_frequency = 0.0; }, "table_ripple_frequency");
  expect_field([](SimOptions& o) { o.table_ripple_frequency = 600.0; }, "table_ripple_frequency");
}

}  // namespace
}  // namespace twinspin::sim
