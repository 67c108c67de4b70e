// The GNSS intake checks (daemon/gnss_intake.h) and the escaping of bus text for people
// (daemon/bus/printable.h).
#include <limits>

#include <gtest/gtest.h>

#include "daemon/bus/printable.h"
#include "daemon/gnss_intake.h"

using namespace twinspin;
using namespace twinspin::daemon;

namespace {
constexpr std::int64_t kS = 1'000'000'000;

GnssFix good_fix() {
  GnssFix f;
  f.t = 10.0;
  f.lat = 0.8;
  f.lon = 0.1;
  f.v_n = Vec3(3.0, 4.0, 0.0);
  f.sigma_v = 0.1;
  return f;
}
}  // namespace

TEST(GnssIntake, StampsInTheFutureOrTooOldAreRefused) {
  const GnssLimits lim{0.05, 1.0, 100.0};
  const std::int64_t now = 5000 * kS;
  EXPECT_EQ(check_stamp(now, now, lim), GnssVerdict::kOk);
  EXPECT_EQ(check_stamp(now - kS / 2, now, lim), GnssVerdict::kOk);
  EXPECT_EQ(check_stamp(now + kS / 100, now, lim), GnssVerdict::kOk);  // 10 ms: clock jitter
  EXPECT_EQ(check_stamp(now + kS / 10, now, lim), GnssVerdict::kFuture);
  EXPECT_EQ(check_stamp(now + 3600 * kS, now, lim), GnssVerdict::kFuture);
  EXPECT_EQ(check_stamp(std::numeric_limits<std::int64_t>::max(), now, lim), GnssVerdict::kFuture);
  EXPECT_EQ(check_stamp(now - 2 * kS, now, lim), GnssVerdict::kStale);
  EXPECT_EQ(check_stamp(std::numeric_limits<std::int64_t>::min(), now, lim), GnssVerdict::kStale);
  EXPECT_EQ(check_stamp(0, now, lim), GnssVerdict::kStale);
}

TEST(GnssIntake, ContentMustBeFiniteWithAPlausibleSigmaAndSpeed) {
  const GnssLimits lim{0.05, 1.0, 100.0};
  EXPECT_EQ(check_fix(good_fix(), lim), GnssVerdict::kOk);
  GnssFix f = good_fix();
  f.v_n = Vec3(99.0, 0.0, 10.0);  // 99.5 m/s
  EXPECT_EQ(check_fix(f, lim), GnssVerdict::kOk);
  f.v_n = Vec3(0.0, 0.0, 101.0);
  EXPECT_EQ(check_fix(f, lim), GnssVerdict::kSpeed);
  f.v_n = Vec3(1e300, 1e300, 0.0);  // overflows to inf in the norm
  EXPECT_EQ(check_fix(f, lim), GnssVerdict::kSpeed);
  f = good_fix();
  f.v_n.y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(check_fix(f, lim), GnssVerdict::kInvalid);
  f = good_fix();
  f.lat = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(check_fix(f, lim), GnssVerdict::kInvalid);
  for (const double s : {0.0, -1.0, 1e6, std::numeric_limits<double>::quiet_NaN()}) {
    f = good_fix();
    f.sigma_v = s;
    EXPECT_EQ(check_fix(f, lim), GnssVerdict::kInvalid) << s;
  }
  f = good_fix();
  f.sigma_p = -1.0;
  EXPECT_EQ(check_fix(f, lim), GnssVerdict::kInvalid);
  f.sigma_p = std::numeric_limits<double>::quiet_NaN();  // not reported: allowed
  EXPECT_EQ(check_fix(f, lim), GnssVerdict::kOk);
}

TEST(GnssIntake, ABusFixConvertsWithoutATime) {
  twinspin_bus_GnssFix b{};
  b.latitude_rad = 0.5;
  b.velocity_enu[1] = 2.0;
  b.sigma_velocity_mps = 0.2;
  const GnssFix f = from_bus(b);
  EXPECT_TRUE(std::isnan(f.t));
  EXPECT_DOUBLE_EQ(f.lat, 0.5);
  EXPECT_DOUBLE_EQ(f.v_n.y(), 2.0);
  EXPECT_DOUBLE_EQ(f.sigma_v, 0.2);
}

TEST(Printable, TerminalEscapesAndControlCharactersAreShownNotSent) {
  using bus::printable;
  EXPECT_EQ(printable("alignment started"), "alignment started");
  EXPECT_EQ(printable("\x1b[2J\x1b]0;owned\x07"), "\\x1b[2J\\x1b]0;owned\\x07");
  EXPECT_EQ(printable("a\nb\rc\td\x7f"), "a\\x0ab\\x0dc\\x09d\\x7f");
  EXPECT_EQ(printable("back\\slash"), "back\\\\slash");
  EXPECT_EQ(printable("\xc2\x9b"
                      "31m"),
            "\\xc2\\x9b31m");  // C1 CSI in UTF-8
  EXPECT_EQ(printable(std::string("nul\0x", 5)), "nul\\x00x");
  EXPECT_EQ(printable("abcdef", 3), "abc...");
  const std::string out = printable(std::string(1000, '\x1b'));
  EXPECT_EQ(out.find('\x1b'), std::string::npos);
}
