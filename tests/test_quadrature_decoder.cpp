// Quadrature decoding against the encoder emulator: 10 k edges/s with jitter, bounce and
// late level reads, dropped edges and reader stalls (lost counts found at the index),
// the Gray table itself, and angle_at between edges.
#include <cmath>
#include <functional>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "sensors/hw/encoder_emulator.h"
#include "sensors/hw/quadrature_decoder.h"

namespace twinspin::hw {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr int kCounts = 10000;

LineLevels lv(double t, bool a, bool b, bool index = false) {
  return {nanoseconds(t), static_cast<std::uint8_t>((a ? 1 : 0) | (b ? 2 : 0) | (index ? 4 : 0))};
}

TEST(QuadratureDecoder, GrayTableCountsStepsBothWaysAndFlagsDoubleSteps) {
  QuadratureDecoder d;
  d.start(lv(0.0, false, false));
  // Forward: (A, B) = 00 → 01 → 11 → 10 → 00.
  const bool fwd[5][2] = {{false, true}, {true, true}, {true, false}, {false, false}, {false, true}};
  for (int i = 0; i < 5; ++i) d.on_levels(lv(0.001 * (i + 1), fwd[i][0], fwd[i][1]));
  EXPECT_EQ(d.count(), 5);
  for (int i = 3; i >= 0; --i) d.on_levels(lv(0.01 + 0.001 * i, fwd[i][0], fwd[i][1]));
  EXPECT_EQ(d.count(), 1);
  EXPECT_EQ(d.health().illegal_transitions, 0u);
  d.on_levels(lv(0.02, false, false));  // the backward run ended on 01: 01 → 00 is one more step back
  EXPECT_EQ(d.count(), 0);
  d.on_levels(lv(0.03, true, true));  // 00 → 11: both lines changed
  EXPECT_EQ(d.health().illegal_transitions, 1u);
  EXPECT_EQ(d.count(), -2) << "an illegal transition is taken as two steps in the last direction";
  // An event that reports its line's current level is redundant, not a count.
  d.on_event({nanoseconds(0.04), 1, true});
  EXPECT_EQ(d.count(), -2);
  EXPECT_EQ(d.health().redundant_edges, 1u);
}

TEST(QuadratureDecoder, IndexSetsTheZeroAndFindsLostCounts) {
  QuadratureOptions o;
  o.counts_per_rev = 8;  // two Gray cycles a revolution: small enough to write out
  QuadratureDecoder d(o);
  d.start(lv(0.0, false, false));
  const bool seq[4][2] = {{false, true}, {true, true}, {true, false}, {false, false}};
  double t = 0.0;
  int phase = 0;
  auto forward = [&](int n) {
    for (int i = 0; i < n; ++i) {
      t += 1e-3;
      d.on_levels(lv(t, seq[phase][0], seq[phase][1]));
      phase = (phase + 1) % 4;
    }
  };
  forward(3);
  d.on_event({nanoseconds(t), 2, true});  // index
  d.on_event({nanoseconds(t), 2, false});
  EXPECT_TRUE(d.health().index_seen);
  EXPECT_EQ(d.count(), 0);
  forward(8);  // one revolution
  d.on_event({nanoseconds(t), 2, true});
  d.on_event({nanoseconds(t), 2, false});
  EXPECT_EQ(d.health().lost_count_events, 0u);
  EXPECT_EQ(d.count(), 8);
  forward(4);                             // then four counts go by unseen (a whole Gray cycle: invisible in the levels)
  d.on_event({nanoseconds(t), 2, true});  // one revolution later in truth: count says 12, not 16
  EXPECT_EQ(d.health().lost_count_events, 1u);
  EXPECT_EQ(d.health().lost_counts, 4u);
  EXPECT_EQ(d.health().last_index_error, -4);
  EXPECT_EQ(d.count(), 16) << "resync_on_index corrects the count by the loss";
}

// Drives an emulator along a trajectory and a decoder from its events, reading every
// read_interval_s (with optional stalls), checking the count after each read.
struct EncoderRun {
  EncoderEmulatorOptions emu;
  QuadratureOptions dec;
  double read_interval_s = 1e-3;
  double feed_dt_s = 5e-6;
  std::function<double(double)> angle;            // rad, the true trajectory
  std::function<bool(double)> stalled = nullptr;  // the reader sleeps here
  int worst_count_error = 0;                      // after the index is seen, |decoder - truth| at reads
  double worst_angle_error_counts = 0.0;          // angle_at at the midpoints between reads
  std::function<bool(double)> check_angle = [](double) { return true; };

  QuadratureDecoder run(double duration, EncoderEmulator* out_emu = nullptr) {
    EncoderEmulator e(emu);
    QuadratureDecoder d(dec);
    e.feed(0.0, angle(0.0));
    d.start(e.levels());
    std::array<EdgeEvent, 256> buf{};
    double next_read = read_interval_s;
    const auto steps = static_cast<long>(std::floor(duration / feed_dt_s + 1e-9));
    for (long k = 1; k <= steps; ++k) {
      const double t = static_cast<double>(k) * feed_dt_s;
      e.feed(t, angle(t));
      if (t < next_read) continue;
      next_read += read_interval_s;
      if (stalled && stalled(t)) continue;
      for (std::size_t n = 0; (n = e.read(buf, std::chrono::nanoseconds(0))) > 0;) {
        for (std::size_t i = 0; i < n; ++i) d.on_event(buf[i]);
      }
      d.on_levels(e.levels());
      if (d.health().index_seen) {
        const int err = static_cast<int>(d.count() - (e.true_count() - emu.index_count));
        worst_count_error = std::max(worst_count_error, std::abs(err));
        const double tm = t - 0.5 * read_interval_s;
        if (check_angle(tm)) {
          const auto a = d.angle_at(tm);
          if (a) {
            const double truth = angle(tm) * kCounts / kTwoPi - emu.index_count;
            worst_angle_error_counts = std::max(worst_angle_error_counts, std::abs(*a / d.radians_per_count() - truth));
          }
        }
      }
    }
    for (std::size_t n = 0; (n = e.read(buf, std::chrono::nanoseconds(0))) > 0;) {  // what is left at the end
      for (std::size_t i = 0; i < n; ++i) d.on_event(buf[i]);
    }
    if (out_emu != nullptr) *out_emu = e;
    return d;
  }
};

// 1 rev/s = 10 000 counts/s = 10 k edges/s, forward for 2.5 s, then back.
double spin(double t) { return t < 2.5 ? kTwoPi * t : kTwoPi * (5.0 - t); }
bool away_from_reversal(double t) { return std::abs(t - 2.5) > 2e-3; }

TEST(QuadratureDecoder, DecodesTenThousandEdgesPerSecondWithJitterExactly) {
  EncoderRun r;
  r.emu.jitter_s = 2e-6;
  r.emu.index_count = 1234;
  r.angle = spin;
  r.check_angle = away_from_reversal;
  EncoderEmulator e;
  const QuadratureDecoder d = r.run(4.5, &e);
  EXPECT_EQ(e.stats().overflowed, 0u);
  EXPECT_GT(e.stats().edges, 44000u);
  EXPECT_EQ(d.health().edges, e.stats().edges);
  EXPECT_EQ(d.health().illegal_transitions, 0u);
  EXPECT_EQ(d.health().redundant_edges, 0u);
  EXPECT_EQ(d.health().lost_count_events, 0u);
  EXPECT_GE(d.health().index_pulses, 4u);
  EXPECT_EQ(r.worst_count_error, 0);
  // Interpolation between edges at constant speed: the time-stamp jitter (2 µs × 10 k
  // counts/s = 0.02 count RMS) is all that is left.
  RecordProperty("angle_at_worst_error_counts", std::to_string(r.worst_angle_error_counts));
  EXPECT_LT(r.worst_angle_error_counts, 0.15);
}

TEST(QuadratureDecoder, BounceAndLateLevelReadsDoNotMiscount) {
  EncoderRun r;
  r.emu.jitter_s = 2e-6;
  r.emu.bounce_probability = 0.05;
  r.emu.bounce_width_s = 2e-6;
  r.emu.type_latency_s = 5e-6;  // the bounce pair all reports the final level
  r.angle = spin;
  EncoderEmulator e;
  const QuadratureDecoder d = r.run(4.5, &e);
  EXPECT_GT(e.stats().bounces, 1000u);
  EXPECT_GT(d.health().redundant_edges, 2 * e.stats().bounces - 10);
  EXPECT_EQ(d.health().illegal_transitions, 0u);
  EXPECT_EQ(d.health().lost_count_events, 0u);
  EXPECT_EQ(r.worst_count_error, 0);
}

TEST(QuadratureDecoder, DroppedEdgesAreFoundAsLostCountsAtTheIndex) {
  EncoderRun r;
  r.emu.drop_probability = 2e-4;  // ~10 missed IRQs in 50 000 edges
  r.emu.seed = 5;
  r.angle = [](double t) { return kTwoPi * t; };
  EncoderEmulator e;
  const QuadratureDecoder d = r.run(5.05, &e);
  ASSERT_GT(e.stats().dropped, 3u);
  RecordProperty("dropped_edges", std::to_string(e.stats().dropped));
  RecordProperty("lost_count_events", std::to_string(d.health().lost_count_events));
  RecordProperty("lost_counts", std::to_string(d.health().lost_counts));
  EXPECT_GE(d.health().lost_count_events, 1u);
  EXPECT_GT(d.health().lost_counts, 0u);
  // Just after the last index pulse (t = 5 s) the count was corrected.
  EXPECT_LE(std::abs(d.count() - (e.true_count() - 0)), 2);

  QuadratureOptions keep;
  keep.resync_on_index = false;
  r.dec = keep;
  EncoderEmulator e2;
  const QuadratureDecoder d2 = r.run(5.05, &e2);
  EXPECT_NE(d2.count(), e2.true_count()) << "without the index resync the lost counts stay";
  EXPECT_EQ(std::abs(d2.health().last_index_error), std::abs(d2.count() - e2.true_count()));
}

TEST(QuadratureDecoder, AReaderStallOverflowsTheKernelBufferAndIsReported) {
  EncoderRun r;
  r.angle = [](double t) { return kTwoPi * t; };
  r.stalled = [](double t) { return t > 1.3 && t < 1.31; };  // 10 ms asleep: 50 edges a line, 16 kept
  EncoderEmulator e;
  const QuadratureDecoder d = r.run(2.05, &e);
  EXPECT_GT(e.stats().overflowed, 0u);
  RecordProperty("overflowed_events", std::to_string(e.stats().overflowed));
  RecordProperty("lost_counts", std::to_string(d.health().lost_counts));
  RecordProperty("illegal_transitions", std::to_string(d.health().illegal_transitions));
  EXPECT_GE(d.health().lost_count_events, 1u);
  EXPECT_LE(std::abs(d.count() - e.true_count()), 2) << "corrected at the index after the stall";
}

TEST(QuadratureDecoder, AngleAtInterpolatesOnlyWhereTheDataAreComplete) {
  QuadratureDecoder d;
  d.start(lv(0.0, false, false));
  d.on_event({nanoseconds(1.0), 1, true});  // B rises: 00 → 01, count 1 (boundary 0.5)
  d.on_event({nanoseconds(2.0), 0, true});  // A rises: 01 → 11, count 2 (boundary 1.5)
  d.mark_complete(2.5);
  const double q = d.radians_per_count();
  ASSERT_TRUE(d.angle_at(1.5).has_value());
  EXPECT_NEAR(*d.angle_at(1.5) / q, 1.0, 1e-12);
  EXPECT_NEAR(*d.angle_at(2.25) / q, 1.75, 1e-12);  // extrapolated at the last rate
  EXPECT_FALSE(d.angle_at(3.0).has_value()) << "events up to 3 s may still come";
  d.mark_complete(10.0);
  EXPECT_NEAR(*d.angle_at(9.0) / q, 2.0, 1e-12) << "long after the last edge: the count's centre";
}

}  // namespace
}  // namespace twinspin::hw
