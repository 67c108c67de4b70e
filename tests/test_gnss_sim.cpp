// Simulated GNSS (gnss_simulator.h) and the *.gnss.csv format (gnss_csv.h): rate, noise
// statistics, outages, outliers; round trip and refusals with file, line and column.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

#include <gtest/gtest.h>

#include "fusion/earth.h"
#include "sensors/csv/gnss_csv.h"
#include "sensors/sim/gnss_simulator.h"

namespace twinspin {
namespace {

struct GnssRun {
  std::vector<GnssFix> fixes;
  std::uint64_t outliers = 0;
};

// 100 Hz rig samples for `duration` s at a fixed place, moving north at 8 m/s.
GnssRun simulate(const sim::GnssOptions& o, double duration, std::uint64_t seed = 3) {
  sim::GnssSimulator rx(o, seed);
  GnssRun r;
  GnssFix fix;
  const sim::Position p{0.9, 0.5, 100.0};
  for (int k = 1; k <= static_cast<int>(duration * 100.0); ++k) {
    if (rx.sample(k / 100.0, p, Vec3(0.0, 8.0, 0.0), fix)) r.fixes.push_back(fix);
  }
  r.outliers = rx.outliers();
  return r;
}

TEST(GnssSim, RateNoiseAndOutages) {
  // GIVEN 5 Hz fixes for 600 s with an outage from 100 s to 160 s
  sim::GnssOptions o;
  o.rate_hz = 5.0;
  o.outages = {{100.0, 160.0}};
  const GnssRun r = simulate(o, 600.0);
  // THEN there are 5 fixes a second except in the outage
  EXPECT_EQ(r.fixes.size(), static_cast<std::size_t>(5 * (600 - 60)));
  for (const GnssFix& f : r.fixes) ASSERT_FALSE(f.t >= 100.0 && f.t < 160.0) << f.t;
  // and the velocity error has the configured sigma, the position error is of the
  // configured size (Gauss–Markov: fewer independent values, looser check)
  double sv = 0.0, sp = 0.0;
  for (const GnssFix& f : r.fixes) {
    sv += std::pow(f.v_n.y() - 8.0, 2);
    sp += std::pow((f.lat - 0.9) * (earth::meridian_radius(0.9) + 100.0), 2);
  }
  const double n = static_cast<double>(r.fixes.size());
  EXPECT_NEAR(std::sqrt(sv / n), o.sigma_v, 0.05 * o.sigma_v);
  EXPECT_GT(std::sqrt(sp / n), 0.3 * o.sigma_p);
  EXPECT_LT(std::sqrt(sp / n), 2.0 * o.sigma_p);
  EXPECT_EQ(r.outliers, 0u);
}

TEST(GnssSim, OutliersAtTheConfiguredRate) {
  sim::GnssOptions o;
  o.rate_hz = 10.0;
  o.outlier_probability = 0.02;
  const GnssRun r = simulate(o, 1000.0);
  const double expected = 0.02 * static_cast<double>(r.fixes.size());
  EXPECT_NEAR(static_cast<double>(r.outliers), expected, 4.0 * std::sqrt(expected));
  int large = 0;  // fixes whose velocity error is beyond 10 sigma: the outliers
  for (const GnssFix& f : r.fixes) large += (f.v_n - Vec3(0, 8, 0)).norm() > 10 * o.sigma_v ? 1 : 0;
  EXPECT_NEAR(large, static_cast<double>(r.outliers), 0.1 * static_cast<double>(r.outliers) + 2);
}

TEST(GnssSim, BadOptionsAreRefusedByName) {
  sim::GnssOptions o;
  o.outages = {{5.0, 1.0}};
  try {
    sim::validate(o);
    FAIL() << "accepted an outage with end < start";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gnss.outages"), std::string::npos) << e.what();
  }
}

class GnssCsv : public ::testing::Test {
 protected:
  std::string path(const char* name) const {
    return (std::filesystem::temp_directory_path() / (std::string("twinspin_gnss_") + name)).string();
  }
};

TEST_F(GnssCsv, RoundTripKeepsEveryField) {
  sim::GnssOptions o;
  o.rate_hz = 2.0;
  const GnssRun r = simulate(o, 10.0);
  {
    csv::GnssWriter w(path("rt.csv"));
    for (const GnssFix& f : r.fixes) w.write(f);
    w.close();
  }
  csv::GnssReader reader(path("rt.csv"));
  GnssFix f;
  std::size_t i = 0;
  while (reader.next(f)) {
    ASSERT_LT(i, r.fixes.size());
    EXPECT_EQ(f.t, r.fixes[i].t);
    EXPECT_EQ(f.lat, r.fixes[i].lat);
    EXPECT_EQ(f.lon, r.fixes[i].lon);
    EXPECT_EQ(f.v_n, r.fixes[i].v_n);
    EXPECT_EQ(f.sigma_p, r.fixes[i].sigma_p);
    ++i;
  }
  EXPECT_EQ(i, r.fixes.size());
}

TEST_F(GnssCsv, MissingColumnAndBadNumberNameThePlace) {
  {
    std::ofstream f(path("bad.csv"));
    f << "t,lat,lon,h,v_e,v_n\n1,0.1,0.2,3,0,0\n";
  }
  try {
    csv::GnssReader reader(path("bad.csv"));
    FAIL() << "accepted a file without v_u";
  } catch (const csv::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("v_u"), std::string::npos) << e.what();
  }
  {
    std::ofstream f(path("bad2.csv"));
    f << "t,lat,lon,h,v_e,v_n,v_u\n1,0.1,0.2,3,0,0,0\n2,0.1,x,3,0,0,0\n";
  }
  csv::GnssReader reader(path("bad2.csv"));
  GnssFix fix;
  EXPECT_TRUE(reader.next(fix));
  EXPECT_TRUE(std::isnan(fix.sigma_v));  // optional column absent
  try {
    reader.next(fix);
    FAIL() << "accepted 'x' as a longitude";
  } catch (const csv::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find(":3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("lon"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace twinspin
