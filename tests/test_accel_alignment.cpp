// Accelerometer alignment (MODEL.md §8, accel_bias_alignment.h) on the simulator: with
// the vehicle still and both tables turning, the biases of both accelerometers and the
// pitch and roll come out within the sigma the fit reports — also when table B's assembly
// angle delta is 1 deg and the fit is given the estimator's delta^ = 0 while levelling;
// with a table stopped the fit refuses.
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "fusion/accel_bias_alignment.h"
#include "fusion/error_filter_options.h"
#include "sensors/sim/rig_simulator.h"

namespace twinspin {
namespace {

struct Aligned {
  AccelBiasAlignment fitter{0.0};  // its sums, for solving again
  AccelAlignment fit;
  TruthRow truth;
  TruthConstants constants;
};

struct AlignSpec {
  double duration = 300.0;  // s
  std::uint64_t seed = 1;
  bool stop_b = false;
  std::optional<double> delta_true;  // rad; unset: drawn from its prior (Table 1: 1 deg)
  /// The delta (rad) the fit is given, as the estimator's delta^ while levelling; unset:
  /// the truth.
  std::optional<double> delta_given;
  double delta_sigma = 1.0 * kDeg;  // rad, the fit's prior sigma of delta (0: known)
};

Aligned align(const AlignSpec& spec) {
  sim::SimOptions so;
  so.seed = spec.seed;
  so.duration = spec.duration;
  so.profile.kind = sim::ProfileKind::kStill;
  so.profile.initial = Euler{0.3, 2.0 * kDeg, -3.0 * kDeg};
  so.delta = spec.delta_true;
  if (spec.stop_b) so.table_b.kind = motor::ModulationLaw::Kind::kStopped;
  sim::RigSimulator rig(so);
  const double delta_given = spec.delta_given.value_or(rig.constants().delta);
  AccelBiasAlignment al(so.accel_noise_a.x(), spec.delta_sigma);  // per sample at 100 Hz
  SyncedSample s;
  TruthRow t;
  sim::TruthRates rates;
  Aligned a;
  while (rig.next(s, t, rates)) {
    // The angles at the interval's middle (here from the truth's law; the daemon uses the
    // encoder fit).
    const double tm = 0.5 * (rates.t_begin + rates.t_end);
    al.add(so.table_a.angle(tm), so.table_b.angle(tm), delta_given, s.acc_a, s.acc_b);
  }
  a.fitter = al;
  a.fit = al.solve(0.3);
  a.truth = t;
  a.constants = rig.constants();
  return a;
}

// Every bias and pitch and roll of `fit` within 3.5 sigma of the truth.
void expect_within_sigma(const Aligned& a, const AccelAlignment& fit, const std::string& what) {
  ASSERT_TRUE(fit.ok) << fit.reason;
  for (int i = 0; i < 3; ++i) {
    const double sa = std::sqrt(fit.P(3 + i, 3 + i)), sb = std::sqrt(fit.P(6 + i, 6 + i));
    EXPECT_LT(std::abs(fit.bias_a(i) - a.constants.acc_bias_a(i)), 3.5 * sa) << what << " A " << i;
    EXPECT_LT(std::abs(fit.bias_b(i) - a.constants.acc_bias_b(i)), 3.5 * sb) << what << " B " << i;
  }
  const double dp = fit.attitude.pitch - a.truth.euler.pitch, dr = fit.attitude.roll - a.truth.euler.roll;
  std::printf("%s: pitch err %.4f deg (sigma %.4f), roll err %.4f deg (sigma %.4f)\n", what.c_str(), dp / kDeg,
              fit.sigma.pitch / kDeg, dr / kDeg, fit.sigma.roll / kDeg);
  EXPECT_LT(std::abs(dp), 3.5 * fit.sigma.pitch) << what;
  EXPECT_LT(std::abs(dr), 3.5 * fit.sigma.roll) << what;
}

TEST(AccelAlignment, BiasesPitchAndRollWithinTheirSigma) {
  for (std::uint64_t seed : {1, 2, 3}) {
    // GIVEN 300 s still at pitch 2 deg, roll -3 deg, both tables turning, delta known
    AlignSpec spec;
    spec.seed = seed;
    spec.delta_sigma = 0.0;
    const Aligned a = align(spec);
    // THEN every bias and pitch and roll lie within 3.5 sigma of the truth
    expect_within_sigma(a, a.fit, fmt::format("seed {}", seed));
    // and sigma is far below Table 1's 0.05 m/s^2
    for (int i = 0; i < 3; ++i) {
      EXPECT_LT(std::sqrt(a.fit.P(3 + i, 3 + i)), 0.005) << "A " << i;
      EXPECT_LT(std::sqrt(a.fit.P(6 + i, 6 + i)), 0.005) << "B " << i;
    }
  }
}

TEST(AccelAlignment, AssemblyAngleUnknownWhileLevelling) {
  for (std::uint64_t seed : {1, 2, 3, 4, 5}) {
    // GIVEN 300 s still, both tables turning, a true delta of 1 deg (its prior sigma)
    // WHEN the fit is given delta^ = 0, as the estimator's filter has it while levelling
    AlignSpec spec;
    spec.seed = seed;
    spec.delta_true = 1.0 * kDeg;
    spec.delta_given = 0.0;
    const Aligned a = align(spec);
    // THEN the biases and pitch and roll still lie within 3.5 of the sigmas it reports
    expect_within_sigma(a, a.fit, fmt::format("seed {} delta 1 deg", seed));
    // and delta keeps its prior: the accelerometers do not observe it
    EXPECT_NEAR(a.fit.delta, 0.0, 1e-3 * kDeg);
    EXPECT_NEAR(std::sqrt(a.fit.P(AccelAlignment::kDelta, AccelAlignment::kDelta)), 1.0 * kDeg, 1e-3 * kDeg);
    // and its uncertainty is what widens pitch's sigma: sigma_delta |roll| = 0.052 deg
    EXPECT_NEAR(a.fit.sigma.pitch, std::hypot(1.0 * kDeg * 3.0 * kDeg, 0.0021 * kDeg), 0.003 * kDeg);
    // WHEN solved again from the same sums with delta known to 0.01 deg (the filter's
    // estimate once the vehicle has moved)
    const AccelAlignment again = a.fitter.solve(0.3, 1.0 * kDeg, 0.01 * kDeg);
    // THEN pitch is back to the noise-limited sigma and still consistent
    EXPECT_LT(again.sigma.pitch, 0.003 * kDeg);
    expect_within_sigma(a, again, fmt::format("seed {} delta 1 deg, solved again", seed));
  }
}

TEST(AccelAlignment, StoppedTableIsNotObservable) {
  AlignSpec spec;
  spec.duration = 100.0;
  spec.stop_b = true;
  const Aligned a = align(spec);
  EXPECT_FALSE(a.fit.ok);
  EXPECT_NE(std::string(a.fit.reason).find("not separable"), std::string::npos) << a.fit.reason;
}

}  // namespace
}  // namespace twinspin
