// Time stamps for a sensor that samples on its own oscillator and is read in batches
// (a FIFO): the chip's period is measured (chip clocks are a few % off nominal and drift
// with temperature) and each sample gets host time.
//
// Every read is an observation (t, k): sample number k (counted since the last break) came
// at or before t. A read time is an upper bound (the FIFO count was read at t); a
// data-ready edge (the INT line's libgpiod event time, CLOCK_MONOTONIC) is exact when
// it is the newest sample's (read soon after the edge, as the sensor thread does). With
// the period P, each observation bounds the phase: t0 <= t - k P. The clock keeps the
// tightest bound (the lower envelope) of each window of `window_reads` observations and
// of a few past windows:
//  * the period is the slope between the envelope point of the oldest kept window and the
//    newest one (drift is followed over history_windows × window_reads reads);
//  * the phase is the tightest bound of the current and the previous window; with reads
//    at random phases its bias is about P / window_reads, with edges it is zero.
// PX4 stamps with the interrupt time when fresh, ArduPilot tracks the rate slowly, Linux
// back-dates each sample from an estimated period: this does the three with one model.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

namespace twinspin::hw {

struct SampleClockOptions {
  int window_reads = 32;               // observations per envelope window
  int history_windows = 8;             // past windows kept for the period (1..16)
  std::int64_t min_period_span = 50;   // samples between envelope points before the period is measured
  double max_period_error = 0.1;       // relative to nominal: further measurements are rejected
  double newest_edge_fraction = 0.85;  // an edge closer than this × P before the read is the newest sample
};

class SampleClock {
 public:
  explicit SampleClock(double nominal_period_s, SampleClockOptions options = {});

  /// Forget the phase (after lost samples, a FIFO reset); keeps the measured period.
  void break_continuity();
  /// Forget everything, with a new nominal period (after a re-configuration).
  void reset(double nominal_period_s);

  /// Stamps a batch of n >= 1 new consecutive samples whose count was read at t_read.
  /// `edge`: time of the latest data-ready edge seen before the count was read, if any;
  /// it is used when it must be the newest sample (less than a period before t_read and
  /// after the last stamped sample), else the read time is. Returns the time of the newest sample; sample i (0 oldest)
  /// is at newest - (n - 1 - i) * period().
  double stamp(double t_read, std::int64_t n, std::optional<double> edge);
  /// The newest `m` samples of the last batch were not delivered (the read took fewer
  /// frames than the FIFO held): the next batch starts with them.
  void unread(std::int64_t m);

  [[nodiscard]] double period() const { return period_; }
  [[nodiscard]] double nominal_period() const { return nominal_; }
  /// Whether the last batch was stamped from a data-ready edge.
  [[nodiscard]] bool last_from_edge() const { return last_from_edge_; }

 private:
  struct Obs {
    double t = 0.0;
    std::int64_t k = 0;
  };
  static constexpr int kMaxHistory = 16;
  void observe(Obs o);
  void update_period();
  [[nodiscard]] double slack(const Obs& o) const { return o.t - static_cast<double>(o.k) * period_; }

  SampleClockOptions opt_;
  double nominal_;
  double period_;
  bool have_phase_ = false;
  double t_newest_ = 0.0;
  std::int64_t k_newest_ = 0;  // number of the newest stamped sample since the last break
  Obs window_best_;
  int window_count_ = 0;
  std::array<Obs, kMaxHistory> history_{};
  int history_size_ = 0;
  int history_head_ = 0;  // next slot
  bool last_from_edge_ = false;
};

}  // namespace twinspin::hw
