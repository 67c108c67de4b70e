// Accelerometer alignment (MODEL.md §8, accel_bias_alignment.h) on the simulator: with
// the vehicle still and both tables turning, the biases of both accelerometers and the
// pitch and roll come out within the sigma the fit reports; with a table stopped the fit
// refuses.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "fusion/accel_bias_alignment.h"
#include "fusion/error_filter_options.h"
#include "sensors/sim/rig_simulator.h"

namespace twinspin {
namespace {

struct Aligned {
  AccelAlignment fit;
  TruthRow truth;
  TruthConstants constants;
};

Aligned align(double duration, std::uint64_t seed, bool stop_b) {
  sim::SimOptions so;
  so.seed = seed;
  so.duration = duration;
  so.profile.kind = sim::ProfileKind::kStill;
  so.profile.initial = Euler{0.3, 2.0 * kDeg, -3.0 * kDeg};
  if (stop_b) so.table_b.kind = motor::ModulationLaw::Kind::kStopped;
  sim::RigSimulator rig(so);
  AccelBiasAlignment al(so.accel_noise_a.x());  // per sample at 100 Hz
  SyncedSample s;
  TruthRow t;
  sim::TruthRates rates;
  Aligned a;
  while (rig.next(s, t, rates)) {
    // The angles at the interval's middle (here from the truth's law; the daemon uses the
    // encoder fit).
    const double tm = 0.5 * (rates.t_begin + rates.t_end);
    al.add(so.table_a.angle(tm), so.table_b.angle(tm), rig.constants().delta, s.acc_a, s.acc_b);
  }
  a.fit = al.solve(0.3);
  a.truth = t;
  a.constants = rig.constants();
  return a;
}

TEST(AccelAlignment, BiasesPitchAndRollWithinTheirSigma) {
  for (std::uint64_t seed : {1, 2, 3}) {
    // GIVEN 300 s still at pitch 2 deg, roll -3 deg, both tables turning
    const Aligned a = align(300.0, seed, false);
    ASSERT_TRUE(a.fit.ok) << a.fit.reason;
    // THEN every bias lies within 3.5 sigma of the truth and sigma is far below Table 1's 0.05 m/s^2
    for (int i = 0; i < 3; ++i) {
      const double sa = std::sqrt(a.fit.P(3 + i, 3 + i)), sb = std::sqrt(a.fit.P(6 + i, 6 + i));
      EXPECT_LT(std::abs(a.fit.bias_a(i) - a.constants.acc_bias_a(i)), 3.5 * sa) << "seed " << seed << " A " << i;
      EXPECT_LT(std::abs(a.fit.bias_b(i) - a.constants.acc_bias_b(i)), 3.5 * sb) << "seed " << seed << " B " << i;
      EXPECT_LT(sa, 0.005);
      EXPECT_LT(sb, 0.005);
    }
    // and pitch and roll likewise (the accelerometer biases no longer tilt them)
    const double dp = a.fit.attitude.pitch - a.truth.euler.pitch, dr = a.fit.attitude.roll - a.truth.euler.roll;
    std::printf("seed %llu: pitch err %.4f deg (sigma %.4f), roll err %.4f deg (sigma %.4f)\n",
                static_cast<unsigned long long>(seed), dp / kDeg, a.fit.sigma.pitch / kDeg, dr / kDeg,
                a.fit.sigma.roll / kDeg);
    EXPECT_LT(std::abs(dp), 3.5 * a.fit.sigma.pitch);
    EXPECT_LT(std::abs(dr), 3.5 * a.fit.sigma.roll);
  }
}

TEST(AccelAlignment, StoppedTableIsNotObservable) {
  const Aligned a = align(100.0, 1, true);
  EXPECT_FALSE(a.fit.ok);
  EXPECT_NE(std::string(a.fit.reason).find("not separable"), std::string::npos) << a.fit.reason;
}

}  // namespace
}  // namespace twinspin
