#include "sensors/hw/sample_clock.h"

#include <algorithm>
#include <cmath>

namespace twinspin::hw {

SampleClock::SampleClock(double nominal_period_s, SampleClockOptions options)
    : opt_(options), nominal_(nominal_period_s), period_(nominal_period_s) {
  opt_.window_reads = std::max(opt_.window_reads, 1);
  opt_.history_windows = std::clamp(opt_.history_windows, 1, kMaxHistory);
}

void SampleClock::break_continuity() {
  have_phase_ = false;
  k_newest_ = 0;
  window_count_ = 0;
  history_size_ = 0;
  history_head_ = 0;
}

void SampleClock::reset(double nominal_period_s) {
  nominal_ = nominal_period_s;
  period_ = nominal_period_s;
  break_continuity();
}

void SampleClock::update_period() {
  if (history_size_ == 0) return;
  const int oldest = (history_head_ - history_size_ + kMaxHistory) % kMaxHistory;
  const Obs& a = history_[oldest];
  const Obs& b = window_best_;
  const std::int64_t span = b.k - a.k;
  if (span < opt_.min_period_span) return;
  const double measured = (b.t - a.t) / static_cast<double>(span);
  if (std::abs(measured / nominal_ - 1.0) <= opt_.max_period_error) period_ = measured;
}

void SampleClock::observe(Obs o) {
  if (window_count_ == 0 || slack(o) <= slack(window_best_)) window_best_ = o;
  ++window_count_;
  update_period();
  if (window_count_ >= opt_.window_reads) {  // close the window: keep its envelope point
    history_[history_head_] = window_best_;
    history_head_ = (history_head_ + 1) % kMaxHistory;
    history_size_ = std::min(history_size_ + 1, opt_.history_windows);
    window_count_ = 0;
  }
}

double SampleClock::stamp(double t_read, std::int64_t n, std::optional<double> edge) {
  n = std::max<std::int64_t>(n, 1);
  const std::int64_t k = k_newest_ + n;
  last_from_edge_ = false;
  // No sample can follow the edge before t_read when t_read - edge < P: the edge is then
  // the newest sample, exactly. An older edge could belong to any sample of the batch;
  // placing it by the phase goes wrong by a whole period whenever the phase is off by
  // half of one (before the period is measured), so it is not used: the read time is.
  const bool edge_is_newest = edge && *edge <= t_read && t_read - *edge < opt_.newest_edge_fraction * period_ &&
                              (!have_phase_ || *edge > t_newest_ + 0.5 * period_);
  if (edge_is_newest) {
    observe({*edge, k});
    last_from_edge_ = true;
  } else {
    observe({t_read, k});
  }
  // Phase: the tightest bound of this window and the last closed one.
  double s = window_count_ > 0 ? slack(window_best_) : 1e300;
  if (history_size_ > 0) s = std::min(s, slack(history_[(history_head_ - 1 + kMaxHistory) % kMaxHistory]));
  if (window_count_ == 0 && history_size_ == 0) s = t_read - static_cast<double>(k) * period_;
  t_newest_ = s + static_cast<double>(k) * period_;
  k_newest_ = k;
  have_phase_ = true;
  return t_newest_;
}

void SampleClock::unread(std::int64_t m) {
  if (m <= 0 || !have_phase_) return;
  k_newest_ -= m;
  t_newest_ -= static_cast<double>(m) * period_;
}

}  // namespace twinspin::hw
