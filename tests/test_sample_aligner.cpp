// The aligner: IMU B's interval means resampled onto IMU A's intervals (another, drifting
// clock) within a bound far below what point-wise interpolation would give; encoders
// sampled at A's instants; gaps and late data marked invalid, never filled in. Then the
// same end to end: two emulated MPU6050s with different clock rates through the drivers.
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "sensors/hw/encoder_emulator.h"
#include "sensors/hw/mpu6050_driver.h"
#include "sensors/hw/mpu6050_emulator.h"
#include "sensors/hw/quadrature_decoder.h"
#include "sensors/hw/sample_aligner.h"

namespace twinspin::hw {
namespace {

constexpr double kPi = std::numbers::pi;

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

// A smooth rate with the table's kind of content: mean of sin over (t0, t1] is exact.
double sin_mean(double amp, double f_hz, double phase, double t0, double t1) {
  const double w = 2.0 * kPi * f_hz;
  return -amp * (std::cos(w * t1 + phase) - std::cos(w * t0 + phase)) / (w * (t1 - t0));
}
Vec3 gyro_mean(double t0, double t1) {
  return Vec3(sin_mean(0.5, 0.5, 0.0, t0, t1), sin_mean(0.2, 1.3, 1.0, t0, t1), sin_mean(0.05, 0.05, 2.0, t0, t1));
}
Vec3 acc_mean(double t0, double t1) {
  return Vec3(sin_mean(1.0, 0.7, 0.3, t0, t1), sin_mean(0.5, 0.2, 0.0, t0, t1), 9.8 + sin_mean(0.1, 2.0, 0.0, t0, t1));
}
double encoder_truth(double t) { return 1.5 * std::sin(2.0 * kPi * t / 20.0); }

// An encoder that knows the truth, complete up to a time the test sets.
struct FakeEncoder final : AngleSource {
  double until = 1e300;
  double offset = 0.0;
  [[nodiscard]] std::optional<double> angle_at(double t) const override {
    if (t > until) return std::nullopt;
    return encoder_truth(t) + offset;
  }
  [[nodiscard]] double complete_until() const override { return until; }
};

ImuSample sample(double t, double dt) {
  ImuSample s;
  s.t = t;
  s.dt = dt;
  s.gyro = gyro_mean(t - dt, t);
  s.acc = acc_mean(t - dt, t);
  s.temp_c = 25.0;
  return s;
}

// The instants of a chip clock: period p0, drifting by `drift` (relative per second).
std::vector<double> instants(double t_start, double p0, double drift, double duration) {
  std::vector<double> t;
  double x = t_start;
  while (x < t_start + duration) {
    t.push_back(x);
    x += p0 * (1.0 - drift * (x - t_start));
  }
  return t;
}

struct Feed {
  std::vector<double> ta, tb;
  std::function<bool(double)> drop_a = [](double) { return false; };
  std::function<bool(double)> drop_b = [](double) { return false; };
};

// Pushes both streams in time order and pops as it goes (t_now = the latest instant pushed).
std::vector<SyncedSample> align(SampleAligner& al, const Feed& f, double t_end_now) {
  std::vector<SyncedSample> rows;
  std::array<SyncedSample, 64> buf{};
  std::size_t ia = 0, ib = 0;
  while (ia < f.ta.size() || ib < f.tb.size()) {
    const bool take_a = ib >= f.tb.size() || (ia < f.ta.size() && f.ta[ia] <= f.tb[ib]);
    const double t = take_a ? f.ta[ia] : f.tb[ib];
    if (take_a) {
      const double dt = ia > 0 ? t - f.ta[ia - 1] : f.ta[1] - f.ta[0];
      if (!f.drop_a(t)) al.push_a(sample(t, dt));
      ++ia;
    } else {
      const double dt = ib > 0 ? t - f.tb[ib - 1] : f.tb[1] - f.tb[0];
      if (!f.drop_b(t)) al.push_b(sample(t, dt));
      ++ib;
    }
    for (std::size_t n = 0; (n = al.pop(t, buf)) > 0;) rows.insert(rows.end(), buf.begin(), buf.begin() + n);
  }
  for (std::size_t n = 0; (n = al.pop(t_end_now, buf)) > 0;) rows.insert(rows.end(), buf.begin(), buf.begin() + n);
  return rows;
}

TEST(SampleAligner, ResamplesImuBOntoImuAsIntervalsWithinTheCubicBound) {
  FakeEncoder ea, eb;
  eb.offset = 0.25;
  SampleAligner al(ea, eb);
  Feed f;
  f.ta = instants(10.0123, 0.0101, 0.0, 30.0);    // A: 1 % slow
  f.tb = instants(10.0031, 0.00985, 2e-4, 30.0);  // B: 1.5 % fast and drifting
  const auto rows = align(al, f, 1e300);
  ASSERT_GT(rows.size(), 2900u);
  double worst_gyro = 0.0, worst_acc = 0.0, worst_naive = 0.0;
  std::size_t compared = 0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const SyncedSample& r = rows[k];
    ASSERT_GT(r.t, rows[k - 1].t);
    EXPECT_EQ(r.t, f.ta[k]);
    EXPECT_DOUBLE_EQ(r.enc_a, encoder_truth(r.t)) << "encoders are point samples at the row's instant";
    EXPECT_DOUBLE_EQ(r.enc_b, encoder_truth(r.t) + 0.25);
    if (!r.valid_b) continue;
    const double t0 = rows[k - 1].t;
    worst_gyro = std::max(worst_gyro, (r.gyro_b - gyro_mean(t0, r.t)).cwiseAbs().maxCoeff());
    worst_acc = std::max(worst_acc, (r.acc_b - acc_mean(t0, r.t)).cwiseAbs().maxCoeff());
    // What taking B's mean as a point value at its interval's middle would give.
    worst_naive = std::max(worst_naive, std::abs(gyro_mean(t0 - 0.004, r.t - 0.004).x() - gyro_mean(t0, r.t).x()));
    ++compared;
  }
  EXPECT_GT(compared, rows.size() - 5);  // only the first rows lack B instants before them
  RecordProperty("gyro_b_worst_error_rad_s", num(worst_gyro));
  RecordProperty("acc_b_worst_error_m_s2", num(worst_acc));
  // Cubic through four instants 10 ms apart, |d3w/dt3| <= 0.5 pi^3 = 15.5 rad/s^4:
  // |error of I| <= P^4 / 24 * 15.5 * 9/16 = 3.6e-9 rad over a 10 ms interval: 3.6e-7 rad/s.
  EXPECT_LT(worst_gyro, 1e-6) << "worst " << worst_gyro << " rad/s (a 4 ms misalignment costs " << worst_naive << ")";
  EXPECT_LT(worst_acc, 1e-5);
  EXPECT_GT(worst_naive, 100.0 * worst_gyro);
}

TEST(SampleAligner, GapsAndLateDataAreMarkedInvalidNotFilledIn) {
  FakeEncoder ea, eb;
  SampleAligner al(ea, eb);
  Feed f;
  f.ta = instants(0.0, 0.01, 0.0, 4.0);
  f.tb = instants(0.004, 0.0098, 0.0, 3.0);  // B stops at 3 s: the rows after it are late
  f.drop_b = [](double t) { return t > 1.0 && t < 1.1; };
  f.drop_a = [](double t) { return t > 2.005 && t < 2.045; };
  ea.until = 3.5;  // encoder A knows nothing after 3.5 s
  const auto rows = align(al, f, 10.0);
  ASSERT_EQ(rows.size(), f.ta.size()) << "one row per A instant, missing ones included";
  std::size_t without_a = 0, without_b = 0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const SyncedSample& r = rows[k];
    if (k > 0) {
      ASSERT_GT(r.t, rows[k - 1].t);
      EXPECT_NEAR(r.t - rows[k - 1].t, 0.01, 1e-9) << "fill rows sit on A's period";
    }
    const bool a_gap = r.t > 2.005 && r.t < 2.045;
    EXPECT_EQ(r.valid_a, !a_gap) << "t = " << r.t;
    if (a_gap) {
      EXPECT_TRUE(std::isnan(r.gyro_a.x()));
      ++without_a;
    }
    // B is unknown on rows whose interval touches B's gap (1.0, 1.1) plus the interval
    // that starts a new segment, and after B stopped (3 s, less the cubic's two instants).
    const bool b_gap = r.t > 1.0 - 1e-9 && r.t < 1.1 + 0.0098 + 0.01;
    const bool b_stopped = r.t > 3.0 - 2 * 0.0098 - 1e-9;
    const bool b_not_begun = r.t < 0.004 + 0.01;  // B's first instant is at 4 ms
    if (b_gap || b_stopped || b_not_begun) {
      if (!r.valid_b) ++without_b;
      if (!r.valid_b) {
        EXPECT_TRUE(std::isnan(r.gyro_b.x()));
      }
    } else {
      EXPECT_TRUE(r.valid_b) << "t = " << r.t;
      EXPECT_NEAR(r.gyro_b.x(), gyro_mean(r.t - 0.01, r.t).x(), 1e-6) << "t = " << r.t;
    }
    if (r.t > 3.5) {
      EXPECT_TRUE(std::isnan(r.enc_a)) << "an unknown encoder angle stays unknown";
    } else {
      EXPECT_DOUBLE_EQ(r.enc_a, encoder_truth(r.t));
    }
    EXPECT_DOUBLE_EQ(r.enc_b, encoder_truth(r.t));
  }
  EXPECT_EQ(without_a, 4u);  // 2.01 .. 2.04
  EXPECT_EQ(al.stats().rows_without_a, 4u);
  EXPECT_GE(without_b, 10u + 100u);  // ~11 in B's gap, ~100 after B stopped
  EXPECT_EQ(al.stats().rows_without_b, without_b);
}

TEST(SampleAligner, ASilentImuAKeepsTheRowsAtItsPeriodMarkedMissing) {
  FakeEncoder enc_a, enc_b;
  SampleAligner al(enc_a, enc_b);
  constexpr double kP = 0.01;
  // GIVEN A and B for 1 s, then A silent (lost) while B goes on to 3 s
  for (int k = 1; k <= 300; ++k) {
    const double t = k * kP;
    if (k <= 100) al.push_a(sample(t, kP));
    al.push_b(sample(t + 0.003, kP));
  }
  std::vector<SyncedSample> rows(SampleAligner::kQueue);
  // WHEN the silent A is filled up to now = 3 s
  al.fill_missing_a(3.0, kP);
  const std::size_t n = al.pop(3.0, rows);
  // THEN rows come on A's period up to late_after_s before now, A missing, B there
  ASSERT_GT(n, 270u);
  std::size_t filled = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) {
      EXPECT_NEAR(rows[i].t - rows[i - 1].t, kP, 1e-9);
    }
    if (rows[i].t <= 1.0 + 1e-9) continue;
    ++filled;
    EXPECT_FALSE(rows[i].valid_a);
    EXPECT_TRUE(rows[i].valid_b) << rows[i].t;
    EXPECT_TRUE(rows[i].gyro_b.allFinite());
  }
  EXPECT_NEAR(rows[n - 1].t, 3.0 - AlignerOptions{}.late_after_s, kP);
  EXPECT_GT(filled, 170u);
  // AND when A answers again its samples continue after the filled rows
  al.push_a(sample(3.0, kP));
  al.push_b(sample(3.013, kP));
  al.push_b(sample(3.023, kP));
  const std::size_t m = al.pop(3.05, rows);
  ASSERT_GE(m, 1u);
  EXPECT_TRUE(rows[m - 1].valid_a);
  EXPECT_NEAR(rows[m - 1].t, 3.0, 1e-12);
}

TEST(SampleAligner, TwoEmulatedImusWithDifferentClocksEndToEnd) {
  VirtualClock clock(50.0);
  EmulatedI2cBus bus(clock);
  auto truth = [](double t0, double t1) {
    ImuTruth t;
    t.gyro = gyro_mean(t0, t1);
    t.acc = acc_mean(t0, t1);
    return t;
  };
  Mpu6050EmulatorOptions oa, ob;
  oa.clock_scale = 1.02;
  ob.clock_scale = 0.975;
  ob.clock_drift_per_s = 1e-4;
  Mpu6050Emulator emu_a(clock, oa, truth), emu_b(clock, ob, truth);
  bus.attach(0x68, emu_a);
  bus.attach(0x69, emu_b);
  Mpu6050Options da, db;
  db.address = 0x69;
  Mpu6050Driver a(bus, clock, da), b(bus, clock, db);
  ASSERT_TRUE(a.start());
  ASSERT_TRUE(b.start());
  // Encoder A from its emulator through the decoder (the table on encoder_truth); B fake.
  EncoderEmulatorOptions eo;
  eo.jitter_s = 2e-6;
  EncoderEmulator enc_emu(eo);
  enc_emu.feed(clock.now(), encoder_truth(clock.now()));
  QuadratureDecoder dec;
  dec.start(enc_emu.levels());
  FakeEncoder enc_b;
  SampleAligner al(dec, enc_b);
  std::array<EdgeEvent, 256> edges{};
  std::vector<SyncedSample> rows;
  std::array<ImuSample, 32> buf{};
  std::array<SyncedSample, 64> out{};
  while (clock.now() < 70.0) {
    clock.advance(0.004);
    emu_a.catch_up();  // the INT edges happen in real time, not when the bus is next used
    emu_b.catch_up();
    enc_emu.feed(clock.now(), encoder_truth(clock.now()));
    for (std::size_t n = 0; (n = enc_emu.read(edges, std::chrono::nanoseconds(0))) > 0;) {
      for (std::size_t i = 0; i < n; ++i) dec.on_event(edges[i]);
    }
    dec.on_levels(enc_emu.levels());
    for (std::size_t i = 0, n = a.poll(emu_a.last_data_ready(), buf); i < n; ++i) al.push_a(buf[i]);
    for (std::size_t i = 0, n = b.poll(emu_b.last_data_ready(), buf); i < n; ++i) al.push_b(buf[i]);
    for (std::size_t n = 0; (n = al.pop(clock.now(), out)) > 0;) rows.insert(rows.end(), out.begin(), out.begin() + n);
  }
  ASSERT_GT(rows.size(), 1900u);
  const double lsb = 1.0 / 65.5 * kPi / 180.0;  // 500 deg/s range
  double worst = 0.0, worst_enc = 0.0;
  std::size_t valid = 0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const SyncedSample& r = rows[k];
    ASSERT_GT(r.t, rows[k - 1].t);
    if (r.t < 52.0) continue;  // after both periods are measured
    EXPECT_TRUE(r.valid_a && r.valid_b) << "t = " << r.t;
    if (!r.valid_a || !r.valid_b) continue;
    ++valid;
    const Vec3 exact = gyro_mean(rows[k - 1].t, r.t);
    EXPECT_LT((r.gyro_a - exact).cwiseAbs().maxCoeff(), 0.5 * lsb + 1e-9);
    worst = std::max(worst, (r.gyro_b - exact).cwiseAbs().maxCoeff());
    ASSERT_TRUE(std::isfinite(r.enc_a)) << "t = " << r.t;
    worst_enc = std::max(worst_enc, std::abs(r.enc_a - encoder_truth(r.t)));
    EXPECT_DOUBLE_EQ(r.enc_b, encoder_truth(r.t));
  }
  // The decoded encoder at the rows' instants: within a count (quantisation is half).
  const double count = 2.0 * kPi / 10000.0;
  RecordProperty("encoder_at_row_worst_error_counts", num(worst_enc / count));
  EXPECT_LT(worst_enc, count);
  EXPECT_EQ(dec.health().illegal_transitions, 0u);
  EXPECT_EQ(dec.health().lost_count_events, 0u);
  EXPECT_GT(valid, 1800u);
  RecordProperty("end_to_end_gyro_b_worst_error_lsb", num(worst / lsb));
  // B's samples carry half an LSB of rounding each; the resampled mean mixes neighbours.
  EXPECT_LT(worst, 1.0 * lsb);
  // Rows lack B only in the first second, before B's first instants and where B's stamps
  // step while its period is first measured (a step over 1.5 periods counts as a gap).
  RecordProperty("rows_without_b_at_start", std::to_string(al.stats().rows_without_b));
  EXPECT_LE(al.stats().rows_without_b, 10u);
  EXPECT_EQ(al.stats().rows_without_a, 0u);
}

}  // namespace
}  // namespace twinspin::hw
