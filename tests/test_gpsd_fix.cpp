// gpsd TPV reports as GnssFix messages (daemon/gpsd_fix.h): the stamp on the samples' time
// base (the report's time when it agrees with the wall clock, else the receive time minus
// the latency), one fix per epoch, the velocity in ENU and its sigma from the report.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "daemon/gnss_intake.h"
#include "daemon/gpsd_fix.h"

using namespace twinspin::daemon;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;
constexpr std::int64_t kMono = 5'000'000'000'000;  // ns, CLOCK_MONOTONIC at reception
constexpr double kWall = 1.8e9;                    // s, the wall clock at reception (2027)
/// A double of Unix seconds resolves 0.24 us: stamps from a report's time agree to 1 us.
constexpr double kUnixResolutionNs = 1000.0;

/// A 3D fix at `time` moving 2 m/s north-east, no error fields.
GpsdReport report(double time) {
  GpsdReport r;
  r.mode = 3;
  r.time_unix_s = time;
  r.lat_deg = 59.94;
  r.lon_deg = 30.3;
  r.height_m = 20.0;
  r.speed_mps = 2.0;
  r.track_deg = 45.0;
  r.climb_mps = kNaN;
  r.vel_n_mps = r.vel_e_mps = r.vel_d_mps = kNaN;
  r.eps_mps = r.epx_m = r.epy_m = kNaN;
  return r;
}

}  // namespace

TEST(GpsdFix, AReportTimeThatAgreesWithTheWallClockPlacesTheFixByItsAge) {
  GpsdOptions o;  // latency 0.1 s, trusted within 1 s
  bool receive_time = true;
  // 0.35 s old on arrival: stamped 0.35 s before the reception
  EXPECT_NEAR(static_cast<double>(gpsd_stamp_ns(kWall - 0.35, kMono, kWall, o, receive_time)),
              static_cast<double>(kMono - 350'000'000), kUnixResolutionNs);
  EXPECT_FALSE(receive_time);
}

TEST(GpsdFix, AReportTimeFarFromTheWallClockOrMissingPlacesTheFixAtReceiveTimeMinusLatency) {
  GpsdOptions o;
  o.latency_s = 0.25;
  bool receive_time = false;
  // A replayed log (2000-01-01), a receiver ahead of the clock, no time at all
  for (const double t : {946728000.0, kWall + 5.0, kWall - 1.5, kNaN}) {
    EXPECT_EQ(gpsd_stamp_ns(t, kMono, kWall, o, receive_time), kMono - 250'000'000) << t;
    EXPECT_TRUE(receive_time) << t;
  }
}

TEST(GpsdFix, OneFixPerEpochWithItsEnuVelocityAndTheDefaultSigmaWithoutASpeedError) {
  GpsdOptions o;
  o.sigma_velocity_mps = 0.3;
  GpsdFixMaker maker(o);
  const GpsdConversion c = maker.take(report(kWall - 0.1), kMono, kWall);
  ASSERT_EQ(c.outcome, GpsdOutcome::kFix);
  EXPECT_NEAR(c.fix.velocity_enu[0], std::sqrt(2.0), 1e-12);  // east
  EXPECT_NEAR(c.fix.velocity_enu[1], std::sqrt(2.0), 1e-12);  // north
  EXPECT_EQ(c.fix.velocity_enu[2], 0.0);                      // no climb reported
  EXPECT_NEAR(c.fix.latitude_rad, 59.94 * kPi / 180.0, 1e-15);
  EXPECT_EQ(c.fix.height_m, 20.0);
  EXPECT_EQ(c.fix.sigma_velocity_mps, 0.3);
  EXPECT_TRUE(std::isnan(c.fix.sigma_position_m));
  EXPECT_FALSE(c.receive_time);
  EXPECT_NEAR(static_cast<double>(c.fix.stamp_ns), static_cast<double>(kMono - 100'000'000), kUnixResolutionNs);
  // The next sentence of the same epoch is not a second fix; the next epoch is
  EXPECT_EQ(maker.take(report(kWall - 0.1), kMono + 1000, kWall).outcome, GpsdOutcome::kRepeat);
  EXPECT_EQ(maker.take(report(kWall + 0.9), kMono + 1'000'000'000, kWall + 1.0).outcome, GpsdOutcome::kFix);
  // Such a fix passes the bus fixes' checks
  EXPECT_EQ(check_stamp(c.fix.stamp_ns, kMono, GnssLimits{}), GnssVerdict::kOk);
}

TEST(GpsdFix, TheSpeedErrorGivesTheSigmaAndAnNedVelocityIsPreferred) {
  GpsdFixMaker maker{GpsdOptions{}};
  GpsdReport r = report(100.0);
  r.eps_mps = 0.4;  // 95 %
  r.epx_m = 3.0;
  r.epy_m = 5.0;
  r.vel_n_mps = -1.0;
  r.vel_e_mps = 0.5;
  r.vel_d_mps = 0.2;
  const GpsdConversion c = maker.take(r, kMono, kWall);
  ASSERT_EQ(c.outcome, GpsdOutcome::kFix);
  EXPECT_EQ(c.fix.sigma_velocity_mps, 0.2);
  EXPECT_EQ(c.fix.sigma_position_m, 2.5);
  EXPECT_EQ(c.fix.velocity_enu[0], 0.5);
  EXPECT_EQ(c.fix.velocity_enu[1], -1.0);
  EXPECT_EQ(c.fix.velocity_enu[2], -0.2);
}

TEST(GpsdFix, ASpeedWithoutACourseIsZeroVelocityWithTheSpeedInItsSigma) {
  GpsdOptions o;
  o.sigma_velocity_mps = 0.3;
  GpsdFixMaker maker(o);
  GpsdReport r = report(100.0);
  r.speed_mps = 0.4;
  r.track_deg = kNaN;  // a receiver standing still
  const GpsdConversion c = maker.take(r, kMono, kWall);
  ASSERT_EQ(c.outcome, GpsdOutcome::kFix);
  EXPECT_EQ(c.fix.velocity_enu[0], 0.0);
  EXPECT_EQ(c.fix.velocity_enu[1], 0.0);
  EXPECT_NEAR(c.fix.sigma_velocity_mps, 0.5, 1e-12);
}

TEST(GpsdFix, ReportsWithoutAUsableFixAreNamedNotTaken) {
  GpsdFixMaker maker{GpsdOptions{}};
  GpsdReport r = report(100.0);
  r.mode = 1;
  EXPECT_EQ(maker.take(r, kMono, kWall).outcome, GpsdOutcome::kNoFix);
  r = report(kNaN);
  EXPECT_EQ(maker.take(r, kMono, kWall).outcome, GpsdOutcome::kNoTime);
  r = report(101.0);
  r.lat_deg = kNaN;
  EXPECT_EQ(maker.take(r, kMono, kWall).outcome, GpsdOutcome::kNoPosition);
  r = report(102.0);
  r.speed_mps = kNaN;
  EXPECT_EQ(maker.take(r, kMono, kWall).outcome, GpsdOutcome::kNoVelocity);
  EXPECT_EQ(outcome_text(GpsdOutcome::kNoVelocity), "no velocity");
  // A 2D fix has no height: 0, and the fix is still whole (the aiding uses the velocity)
  r = report(103.0);
  r.mode = 2;
  r.height_m = kNaN;
  const GpsdConversion c = maker.take(r, kMono, kWall);
  ASSERT_EQ(c.outcome, GpsdOutcome::kFix);
  EXPECT_EQ(c.fix.height_m, 0.0);
}
