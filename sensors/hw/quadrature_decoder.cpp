#include "sensors/hw/quadrature_decoder.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace twinspin::hw {

namespace {

// Position of each (A << 1 | B) state in the forward Gray sequence 00 → 01 → 11 → 10.
constexpr std::array<int, 4> kGrayPosition = {0, 1, 3, 2};
constexpr int kIllegal = 99;

// Count change from state a to state b: ±1 for one step, 0 for none, kIllegal for two.
constexpr int gray_delta(std::uint8_t a, std::uint8_t b) {
  const int d = (kGrayPosition[b] - kGrayPosition[a] + 4) % 4;
  return d == 0 ? 0 : d == 1 ? 1 : d == 3 ? -1 : kIllegal;
}

}  // namespace

QuadratureDecoder::QuadratureDecoder(QuadratureOptions options) : opt_(options) {}

double QuadratureDecoder::radians_per_count() const { return 2.0 * std::numbers::pi / opt_.counts_per_rev; }

double QuadratureDecoder::angle() const { return static_cast<double>(count()) * radians_per_count(); }

void QuadratureDecoder::start(const LineLevels& levels) {
  state_ = static_cast<std::uint8_t>((levels.level(opt_.line_a) ? 2 : 0) | (levels.level(opt_.line_b) ? 1 : 0));
  index_level_ = false;
  on_index(levels.level(opt_.line_index));  // starting on the index latches it
  mark_complete(seconds(levels.t_ns));
}

void QuadratureDecoder::step(std::uint8_t new_state, double t) {
  int d = gray_delta(state_, new_state);
  state_ = new_state;
  if (d == 0) {
    ++health_.redundant_edges;
    return;
  }
  if (d == kIllegal) {
    ++health_.illegal_transitions;
    d = 2 * last_dir_;
  } else {
    last_dir_ = d;
  }
  if (opt_.invert) d = -d;
  const std::int64_t before = count_;
  count_ += d;
  history_[head_] = {t, 0.5 * static_cast<double>(before + count_)};
  head_ = (head_ + 1) % kHistory;
  size_ = std::min(size_ + 1, kHistory);
}

void QuadratureDecoder::on_index(bool level) {
  const bool rising = level && !index_level_;
  index_level_ = level;
  if (!rising) return;
  ++health_.index_pulses;
  if (!health_.index_seen) {
    health_.index_seen = true;
    index_ref_ = count_;
    if (opt_.zero_at_index) zero_ = count_;
    return;
  }
  const std::int64_t n = opt_.counts_per_rev;
  std::int64_t err = ((count_ - index_ref_) % n + n) % n;  // [0, n)
  if (err >= n / 2) err -= n;                              // [-n/2, n/2)
  health_.last_index_error = err;
  if (std::abs(err) > opt_.index_tolerance_counts) {
    ++health_.lost_count_events;
    health_.lost_counts += static_cast<std::uint64_t>(std::abs(err));
    if (opt_.resync_on_index) count_ -= err;
  }
}

void QuadratureDecoder::on_event(const EdgeEvent& e) {
  const double t = seconds(e.t_ns);
  if (e.line == opt_.line_index) {
    on_index(e.level);
    return;
  }
  ++health_.edges;
  std::uint8_t s = state_;
  if (e.line == opt_.line_a) s = static_cast<std::uint8_t>((s & 1) | (e.level ? 2 : 0));
  if (e.line == opt_.line_b) s = static_cast<std::uint8_t>((s & 2) | (e.level ? 1 : 0));
  step(s, t);
}

void QuadratureDecoder::on_levels(const LineLevels& l) {
  const auto s = static_cast<std::uint8_t>((l.level(opt_.line_a) ? 2 : 0) | (l.level(opt_.line_b) ? 1 : 0));
  if (s != state_) {
    ++health_.resyncs;
    step(s, seconds(l.t_ns));
  }
  on_index(l.level(opt_.line_index));
  mark_complete(seconds(l.t_ns));
}

std::optional<double> QuadratureDecoder::angle_at(double t) const {
  if (t > complete_until_) return std::nullopt;
  const double q = radians_per_count();
  const auto zero = static_cast<double>(zero_);
  if (size_ == 0) return static_cast<double>(count()) * q;  // never moved
  if (t < edge(0).t) return std::nullopt;                   // older than the history
  const Edge& last = edge(size_ - 1);
  if (t >= last.t) {
    auto pos = static_cast<double>(count_);
    if (size_ >= 2) {
      const Edge& prev = edge(size_ - 2);
      const double dt = last.t - prev.t;
      if (dt > 0.0 && t - last.t < 2.0 * dt) {  // still moving at the last rate: stay in the count
        const double ext = last.position + (last.position - prev.position) * (t - last.t) / dt;
        pos = std::clamp(ext, pos - 0.5, pos + 0.5);
      }
    }
    return (pos - zero) * q;
  }
  // Binary search for the last edge at or before t.
  std::size_t lo = 0, hi = size_ - 1;  // edge(lo).t <= t < edge(hi).t
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    (edge(mid).t <= t ? lo : hi) = mid;
  }
  const Edge& a = edge(lo);
  const Edge& b = edge(hi);
  const double w = b.t > a.t ? (t - a.t) / (b.t - a.t) : 0.0;
  return (a.position + w * (b.position - a.position) - zero) * q;
}

}  // namespace twinspin::hw
