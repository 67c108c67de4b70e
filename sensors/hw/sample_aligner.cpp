#include "sensors/hw/sample_aligner.h"

#include <cmath>
#include <limits>

namespace twinspin::hw {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

SampleAligner::SampleAligner(const AngleSource& encoder_a, const AngleSource& encoder_b, AlignerOptions options)
    : enc_a_(encoder_a), enc_b_(encoder_b), opt_(options) {}

void SampleAligner::enqueue_a(const ImuSample& s) {
  if (a_size_ == kQueue) {
    ++stats_.dropped_a;
    return;
  }
  a_queue_[(a_head_ + a_size_) % kQueue] = s;
  ++a_size_;
  last_a_t_ = s.t;
}

void SampleAligner::push_a(const ImuSample& s) {
  if (!(s.t > last_a_t_) || !(s.dt > 0.0)) {
    ++stats_.dropped_a;
    return;
  }
  if (last_a_t_ > -1e299 && s.t - last_a_t_ > opt_.gap_factor * s.dt) {
    // A gap in A: rows on A's period, marked missing (NaN readings), up to the new sample.
    ImuSample fill;
    fill.dt = s.dt;
    fill.gyro.setConstant(kNaN);
    fill.acc.setConstant(kNaN);
    fill.temp_c = kNaN;
    const double t0 = last_a_t_;
    for (int m = 1; t0 + (m + 0.5) * s.dt < s.t; ++m) {
      fill.t = t0 + m * s.dt;
      enqueue_a(fill);
    }
  }
  enqueue_a(s);
}

void SampleAligner::fill_missing_a(double t_now, double period) {
  if (last_a_t_ < -1e299 || !(period > 0.0)) return;
  ImuSample fill;
  fill.dt = period;
  fill.gyro.setConstant(kNaN);
  fill.acc.setConstant(kNaN);
  fill.temp_c = kNaN;
  while (last_a_t_ + period + opt_.late_after_s < t_now && a_size_ < kQueue) {
    fill.t = last_a_t_ + period;
    enqueue_a(fill);
  }
}

void SampleAligner::push_b(const ImuSample& s) {
  if (!(s.t > last_b_t_) || !(s.dt > 0.0)) {
    ++stats_.dropped_b;
    return;
  }
  Vec6 mean;
  mean << s.gyro, s.acc;
  const bool gap = b_knots_.size() == 0 || s.t - last_b_t_ > opt_.gap_factor * s.dt;
  if (gap) {  // a new segment starts at the beginning of this sample's own interval
    ++b_segment_;
    Knot start;
    start.t = s.t - s.dt;
    start.temp_c = s.temp_c;
    start.segment = b_segment_;
    b_knots_.push(start);
  }
  const Knot& prev = b_knots_.newest();
  Knot k;
  k.t = s.t;
  k.cum = prev.cum + mean * (s.t - prev.t);  // the mean over (t_{j-1}, t_j]
  k.temp_c = s.temp_c;
  k.segment = b_segment_;
  b_knots_.push(k);
  last_b_t_ = s.t;
}

SampleAligner::Ready SampleAligner::b_ready(double t1) const {
  const std::size_t n = b_knots_.size();
  // Two B instants after t1 give the cubic its full stencil there.
  if (n >= 2 && b_knots_[n - 2].t > t1) return Ready::kYes;
  return Ready::kWait;
}

bool SampleAligner::integral_at(double t, Vec6* cum, std::uint64_t* segment, double* temp) const {
  const std::size_t n = b_knots_.size();
  if (n < 2 || t < b_knots_[0].t || t >= b_knots_[n - 1].t) return false;
  std::size_t lo = 0, hi = n - 1;  // knot lo <= t < knot hi
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    (b_knots_[mid].t <= t ? lo : hi) = mid;
  }
  const std::uint64_t seg = b_knots_[lo].segment;
  if (b_knots_[hi].segment != seg) return false;  // t falls in a gap of B
  // Stencil: four instants of the segment around t — lo-1, lo, hi, hi+1 — shifted to one
  // side where the segment ends there (still a cubic), fewer only in a short segment.
  auto in_segment = [&](std::size_t i) { return i < n && b_knots_[i].segment == seg; };
  std::size_t first = lo, last = hi;
  while (last - first < 3) {
    const bool left = first > 0 && in_segment(first - 1);
    const bool right = in_segment(last + 1);
    if (!left && !right) break;
    // Grow on the side that keeps t nearer the middle.
    const bool grow_left = left && (!right || (t - b_knots_[first].t) < (b_knots_[last].t - t));
    if (grow_left) {
      --first;
    } else {
      ++last;
    }
  }
  Vec6 sum = Vec6::Zero();
  for (std::size_t i = first; i <= last; ++i) {  // Lagrange through the stencil's points
    double w = 1.0;
    for (std::size_t j = first; j <= last; ++j)
      if (j != i) w *= (t - b_knots_[j].t) / (b_knots_[i].t - b_knots_[j].t);
    sum += w * b_knots_[i].cum;
  }
  *cum = sum;
  *segment = seg;
  *temp = (t - b_knots_[lo].t < b_knots_[hi].t - t ? b_knots_[lo] : b_knots_[hi]).temp_c;
  return true;
}

void SampleAligner::emit(const ImuSample& a, bool b_late, SyncedSample* row) {
  SyncedSample& r = *row;
  r.t = a.t;
  r.gyro_a = a.gyro;
  r.acc_a = a.acc;
  r.temp_a = a.temp_c;
  r.valid_a = a.gyro.allFinite() && a.acc.allFinite();
  if (!r.valid_a) ++stats_.rows_without_a;

  Vec6 c0, c1;
  std::uint64_t s0 = 0, s1 = 0;
  double temp0 = 0.0, temp1 = 0.0;
  const double t0 = a.t - a.dt;
  const bool b_ok = !b_late && integral_at(t0, &c0, &s0, &temp0) && integral_at(a.t, &c1, &s1, &temp1) && s0 == s1;
  if (b_ok) {
    const Vec6 mean = (c1 - c0) / a.dt;
    r.gyro_b = mean.head<3>();
    r.acc_b = mean.tail<3>();
    r.temp_b = temp1;
    r.valid_b = true;
  } else {
    r.gyro_b.setConstant(kNaN);
    r.acc_b.setConstant(kNaN);
    r.temp_b = kNaN;
    r.valid_b = false;
    ++stats_.rows_without_b;
  }
  const auto ea = enc_a_.angle_at(a.t);  // empty when not complete up to t (late) or too old
  const auto eb = enc_b_.angle_at(a.t);
  r.enc_a = ea.value_or(kNaN);
  r.enc_b = eb.value_or(kNaN);
  if (!ea || !eb) ++stats_.encoder_missing;
  ++stats_.rows;
}

std::size_t SampleAligner::pop(double t_now, std::span<SyncedSample> out) {
  std::size_t n = 0;
  while (a_size_ > 0 && n < out.size()) {
    const ImuSample& a = a_queue_[a_head_];
    const bool late = t_now >= a.t + opt_.late_after_s;
    const bool b_wait = b_ready(a.t) == Ready::kWait;
    const bool enc_wait = enc_a_.complete_until() < a.t || enc_b_.complete_until() < a.t;
    if ((b_wait || enc_wait) && !late) break;
    emit(a, b_wait, &out[n++]);
    a_head_ = (a_head_ + 1) % kQueue;
    --a_size_;
  }
  return n;
}

}  // namespace twinspin::hw
