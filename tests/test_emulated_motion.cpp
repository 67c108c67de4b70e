// What the emulated rig's IMUs feel (daemon/emulated_motion.h): the simulator's errors,
// the gyros' g-sensitivity of MODEL.md §11 included.
#include <gtest/gtest.h>

#include "daemon/emulated_motion.h"
#include "fusion/units.h"
#include "sensors/sim/rig_simulator.h"

using namespace twinspin;

namespace {

sim::SimOptions still_options(double g_sensitivity_dpsg) {
  sim::SimOptions o;
  o.profile.kind = sim::ProfileKind::kStill;
  o.seed = 7;
  o.gyro_g_sensitivity_sigma = g_sensitivity_dpsg * kDpsPerG;
  return o;
}

}  // namespace

TEST(EmulatedMotion, TheGyrosFeelTheirGSensitivityTimesTheirSpecificForce) {
  // GIVEN a still base, the tables standing at 30 and -50 deg, and the same seed's rig with
  // G 0.05 deg/s/g per entry and without
  hw::TableTrack table_a, table_b;
  for (const double t : {0.0, 1.0}) {
    table_a.record(t, 30.0 * kDeg);
    table_b.record(t, -50.0 * kDeg);
  }
  const sim::SimOptions on = still_options(0.05), off = still_options(0.0);
  const daemon::SimulatedMotion with_g(on), without_g(off);
  const sim::RigSimulator rig(on);
  ASSERT_GT(rig.g_sensitivity_a().norm(), 1e-4);  // rad/s per m/s^2: drawn, not zero
  for (int imu = 0; imu < 2; ++imu) {
    const hw::TableTrack& table = imu == 0 ? table_a : table_b;
    const hw::ImuTruth g = with_g.imu(imu, 0.2, 0.21, table), plain = without_g.imu(imu, 0.2, 0.21, table);
    // THEN the gyro reading moves by G f, f the accelerometer's specific force without its
    // bias (MODEL.md §11: J += G f), and the accelerometer does not move
    const Mat3& G = imu == 0 ? rig.g_sensitivity_a() : rig.g_sensitivity_b();
    const Vec3 bias = imu == 0 ? rig.imu_a_errors().accel_bias : rig.imu_b_errors().accel_bias;
    const Vec3 expected = G * (plain.acc - bias);
    EXPECT_GT(expected.norm(), 1e-3) << imu;  // ~0.1 deg/s at 1 g
    EXPECT_LT((g.gyro - plain.gyro - expected).norm(), 1e-12) << imu;
    EXPECT_EQ(g.acc, plain.acc) << imu;
  }
}
