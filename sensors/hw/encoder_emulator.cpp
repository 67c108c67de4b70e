#include "sensors/hw/encoder_emulator.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace twinspin::hw {

namespace {
constexpr std::array<std::uint8_t, 4> kGray = {0b00, 0b01, 0b11, 0b10};  // (A << 1) | B by cell mod 4
constexpr std::uint8_t kA = 0, kB = 1, kIndex = 2;
}  // namespace

EncoderEmulator::EncoderEmulator(EncoderEmulatorOptions options)
    : opt_(options), rng_jitter_(options.seed), rng_drop_(options.seed + 1), rng_bounce_(options.seed + 2) {
  opt_.line_buffer = std::clamp<std::size_t>(opt_.line_buffer, 1, kMaxBuffer);
}

std::uint8_t EncoderEmulator::state_of(std::int64_t cell) { return kGray[((cell % 4) + 4) % 4]; }

bool EncoderEmulator::index_of(std::int64_t cell) const {
  if (!opt_.has_index) return false;
  const std::int64_t n = opt_.counts_per_rev;
  return ((cell - opt_.index_count) % n + n) % n == 0;
}

void EncoderEmulator::emit(std::uint8_t line, double t_true, bool level) {
  Queue& q = queues_[line];
  // The kernel reads the level after the edge: a following edge within the latency wins.
  if (q.size > 0 && t_true - q.last_true_t < opt_.type_latency_s)
    q.ev[(q.head + q.size - 1) % kMaxBuffer].level = level;
  q.last_true_t = t_true;
  if (q.size >= opt_.line_buffer) {  // GPIO v1: a full kfifo drops the newest event
    ++stats_.overflowed;
    return;
  }
  std::normal_distribution<double> jitter(0.0, opt_.jitter_s);
  const double t_stamp = t_true + (opt_.jitter_s > 0.0 ? jitter(rng_jitter_) : 0.0);
  q.ev[(q.head + q.size) % kMaxBuffer] = {nanoseconds(t_stamp), line, level};
  ++q.size;
}

void EncoderEmulator::edge(std::uint8_t line, double t_true, bool level) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (opt_.drop_probability > 0.0 && u(rng_drop_) < opt_.drop_probability) {
    ++stats_.dropped;
  } else {
    emit(line, t_true, level);
  }
  if (opt_.bounce_probability > 0.0 && u(rng_bounce_) < opt_.bounce_probability) {
    ++stats_.bounces;
    emit(line, t_true + 0.5 * opt_.bounce_width_s, !level);
    emit(line, t_true + opt_.bounce_width_s, level);
  }
}

void EncoderEmulator::feed(double t, double angle) {
  const double x = angle * opt_.counts_per_rev / (2.0 * std::numbers::pi);
  if (!started_) {
    started_ = true;
    t_ = t;
    x_ = x;
    cell_ = static_cast<std::int64_t>(std::llround(x));
    return;
  }
  const auto target = static_cast<std::int64_t>(std::llround(x));
  while (cell_ != target) {
    const int dir = target > cell_ ? 1 : -1;
    const double boundary = static_cast<double>(cell_) + 0.5 * dir;  // between cell_ and cell_ + dir
    const double w = x != x_ ? std::clamp((boundary - x_) / (x - x_), 0.0, 1.0) : 1.0;
    const double tc = t_ + w * (t - t_);
    const std::uint8_t before = state_of(cell_);
    const bool index_before = index_of(cell_);
    cell_ += dir;
    const std::uint8_t after = state_of(cell_);
    ++stats_.edges;
    if (((before ^ after) & 2) != 0) edge(kA, tc, (after & 2) != 0);
    if (((before ^ after) & 1) != 0) edge(kB, tc, (after & 1) != 0);
    if (index_of(cell_) != index_before) {
      if (index_of(cell_)) ++stats_.index_pulses;
      emit(kIndex, tc, index_of(cell_));
    }
  }
  t_ = t;
  x_ = x;
}

std::size_t EncoderEmulator::read(std::span<EdgeEvent> out, std::chrono::nanoseconds /*timeout*/) {
  std::size_t n = 0;
  while (n < out.size()) {  // merge the three queues by time stamp
    Queue* best = nullptr;
    for (Queue& q : queues_)
      if (q.size > 0 && (best == nullptr || q.ev[q.head].t_ns < best->ev[best->head].t_ns)) best = &q;
    if (best == nullptr) break;
    out[n++] = best->ev[best->head];
    best->head = (best->head + 1) % kMaxBuffer;
    --best->size;
  }
  return n;
}

LineLevels EncoderEmulator::levels() {
  const std::uint8_t s = state_of(cell_);
  LineLevels l;
  l.t_ns = nanoseconds(t_);
  l.bits = static_cast<std::uint8_t>(((s >> 1) & 1) << kA | (s & 1) << kB | (index_of(cell_) ? 1 : 0) << kIndex);
  return l;
}

}  // namespace twinspin::hw
