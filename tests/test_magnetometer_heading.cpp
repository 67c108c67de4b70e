// Heading from a magnetometer (magnetometer_heading.h) for boards that have one: exact on
// synthetic fields at any tilt, and used by the estimator's alignment.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "fusion/error_filter_options.h"
#include "fusion/magnetometer_heading.h"
#include "fusion/twin_estimator.h"
#include "sensors/sim/rig_simulator.h"

namespace twinspin {
namespace {

/// The field at the site in ENU: horizontal part towards magnetic north (declination D
/// east of true north), dipping down by `dip`.
Vec3 field_n(double declination, double dip) {
  return Vec3(std::sin(declination) * std::cos(dip), std::cos(declination) * std::cos(dip), -std::sin(dip));
}

TEST(MagnetometerHeading, RecoversTheHeadingAtAnyTiltAndDeclination) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> heading(-M_PI, M_PI), tilt(-0.7, 0.7), decl(-0.3, 0.3);
  for (int i = 0; i < 200; ++i) {
    const Euler e{heading(rng), tilt(rng), tilt(rng)};
    const double d = decl(rng);
    const Vec3 m_b = C_b_n_from_euler(e).transpose() * field_n(d, 72.0 * kDeg);  // m_n = C_b_n m_b
    EXPECT_NEAR(wrap_pi(heading_from_magnetometer(m_b, e.pitch, e.roll, d) - e.heading), 0.0, 1e-12) << i;
  }
}

TEST(MagnetometerHeading, VerticalOrZeroFieldGivesNoHeading) {
  EXPECT_TRUE(std::isnan(heading_from_magnetometer(Vec3(0, 0, -1), 0.0, 0.0, 0.0)));
  EXPECT_TRUE(std::isnan(heading_from_magnetometer(Vec3::Zero(), 0.0, 0.0, 0.0)));
}

TEST(MagnetometerHeading, AlignmentTakesItsHeading) {
  // GIVEN a still vehicle at heading 40 deg, pitched 5 deg, and a magnetometer on it
  sim::SimOptions so;
  so.duration = 15.0;
  so.profile.kind = sim::ProfileKind::kStill;
  so.profile.initial = Euler{40.0 * kDeg, 5.0 * kDeg, -3.0 * kDeg};
  sim::RigSimulator rig(so);
  TwinEstimator est;  // configured heading 0
  SyncedSample s;
  TruthRow t;
  Estimate e;
  int used = 0;
  while (rig.next(s, t)) {
    ASSERT_TRUE(est.process(s, e));
    // WHEN the magnetometer's field (true attitude, 5 deg declination) is fed while aligning
    const Vec3 m_b = t.q_b_n.toRotationMatrix().transpose() * field_n(5.0 * kDeg, 72.0 * kDeg);
    if (est.magnetometer(m_b, 5.0 * kDeg, 2.0 * kDeg)) ++used;
  }
  // THEN the alignment used it and the heading starts there (levelling tilt error of a
  // few hundredths of a degree times tan(dip) = 3: far below 0.5 deg), with its sigma
  EXPECT_GT(used, 900);
  EXPECT_EQ(e.mode, Mode::kAutonomous);
  EXPECT_NEAR(wrap_pi(e.euler.heading - 40.0 * kDeg), 0.0, 0.5 * kDeg);
  EXPECT_NEAR(e.sigma_euler.heading, 2.0 * kDeg, 0.2 * kDeg);
  EXPECT_FALSE(est.magnetometer(Vec3(1, 0, 0), 0.0, kDeg));  // not aligning any more
}

}  // namespace
}  // namespace twinspin
