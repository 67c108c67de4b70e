// The sensor thread's time alignment (DATA-FORMATS.md "Synchronised samples"):
// rows at IMU A's instants; IMU B resampled onto them; both encoders sampled there.
//
// Sampling convention: a gyro/accelerometer row at t_k is the mean over (t_{k-1}, t_k];
// encoders are point samples at t_k. IMU B's samples are means over B's own intervals
// on another (drifting) chip clock, so B is not interpolated point-wise: its cumulative
// integral I_B is known exactly at B's instants, I_B is interpolated at t_{k-1} and t_k
// by a cubic through the four B instants around each (error O(P^3 · d³ω/dt³)), and the
// row gets (I_B(t_k) − I_B(t_{k-1})) / (t_k − t_{k-1}). Point-wise interpolation of the
// means would be off by ~P·dω/dt / 8 (tens of °/h at the table's modulation).
//
// Nothing is invented: an A sample missing (a gap in A's stamps) gives rows on A's
// period with valid_a = false and NaN readings; B missing, late (not there
// late_after_s after t_k) or across a gap gives valid_b = false and NaN; an encoder
// angle that is not known gives NaN (the estimator treats a non-finite angle as
// missing). The buffers are fixed: nothing allocates per sample.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include <Eigen/Core>

#include "fusion/ring_buffer.h"
#include "fusion/synced_sample.h"
#include "sensors/hw/angle_source.h"
#include "sensors/hw/imu_sample.h"

namespace twinspin::hw {

struct AlignerOptions {
  double late_after_s = 0.2;  // how long a row waits for B and the encoders
  double gap_factor = 1.5;    // a stamp step longer than this × the period is a gap
};

struct AlignerStats {
  std::uint64_t rows = 0;
  std::uint64_t rows_without_a = 0;   // fill rows in A's gaps
  std::uint64_t rows_without_b = 0;   // B missing, late or across a gap
  std::uint64_t encoder_missing = 0;  // rows with an encoder angle not known (either table)
  std::uint64_t dropped_a = 0;        // A samples not increasing in time, or the queue full
  std::uint64_t dropped_b = 0;
};

class SampleAligner {
 public:
  static constexpr std::size_t kQueue = 512;

  SampleAligner(const AngleSource& encoder_a, const AngleSource& encoder_b, AlignerOptions options = {});

  void push_a(const ImuSample& s);
  void push_b(const ImuSample& s);
  /// A silent (lost, not answering): while its newest instant is more than late_after_s
  /// before t_now, rows go on at `period`, marked missing as in a gap, so the output keeps
  /// its rate; A's next sample continues after them.
  void fill_missing_a(double t_now, double period);
  /// Writes the rows that are ready at host time t_now (oldest first); returns how many.
  std::size_t pop(double t_now, std::span<SyncedSample> out);

  [[nodiscard]] const AlignerStats& stats() const { return stats_; }

 private:
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  struct Knot {  // one B instant: the cumulative integral of (gyro, acc) since its segment began
    double t = 0.0;
    Vec6 cum = Vec6::Zero();
    double temp_c = 0.0;
    std::uint64_t segment = 0;
  };
  enum class Ready { kWait, kYes };
  [[nodiscard]] Ready b_ready(double t1) const;
  /// I_B at t (in the segment of the knots around it); false when t is not inside one segment.
  [[nodiscard]] bool integral_at(double t, Vec6* cum, std::uint64_t* segment, double* temp) const;
  void emit(const ImuSample& a, bool b_late, SyncedSample* row);
  void enqueue_a(const ImuSample& s);

  const AngleSource& enc_a_;
  const AngleSource& enc_b_;
  AlignerOptions opt_;
  AlignerStats stats_;
  std::array<ImuSample, kQueue> a_queue_{};  // A samples (and gap fills) not yet emitted, FIFO
  std::size_t a_head_ = 0;
  std::size_t a_size_ = 0;
  RingBuffer<Knot, kQueue> b_knots_;
  std::uint64_t b_segment_ = 0;
  double last_a_t_ = -1e300;  // the last A instant queued
  double last_b_t_ = -1e300;
};

}  // namespace twinspin::hw
