// An optical incremental encoder and libgpiod 1.6's delivery of its edges, driven by a
// true angle trajectory: A and B in quadrature (×4: counts_per_rev cells a revolution,
// Gray sequence 00 → 01 → 11 → 10 forward), an index pulse one count wide, and the ways
// the delivery goes wrong: time-stamp jitter, dropped edges (missed IRQs), contact bounce,
// the reported level read too late (a following edge within type_latency_s changes it),
// and the kernel's 16-event buffer per line that drops the newest events when the reader
// is late. One RNG per fault, seeded.
#pragma once

#include <array>
#include <cstdint>
#include <random>

#include "sensors/hw/edge_events.h"

namespace twinspin::hw {

struct EncoderEmulatorOptions {
  int counts_per_rev = 10000;
  int index_count = 0;              // the count (mod counts_per_rev) where the index is high
  bool has_index = true;            // false: the index line never rises (broken, not wired)
  double jitter_s = 0.0;            // standard deviation of the time stamps' error
  double drop_probability = 0.0;    // per edge, never delivered
  double bounce_probability = 0.0;  // per edge, followed by a back-and-forth pair
  double bounce_width_s = 2e-6;     // the pair comes within this after the edge
  double type_latency_s = 0.0;      // the level is read this long after the edge
  std::size_t line_buffer = 16;     // events per line held for the reader; newest dropped when full
  std::uint32_t seed = 1;
};

struct EncoderEmulatorStats {
  std::uint64_t edges = 0;       // true A/B edges
  std::uint64_t dropped = 0;     // by drop_probability
  std::uint64_t overflowed = 0;  // by the full line buffer
  std::uint64_t bounces = 0;
  std::uint64_t index_pulses = 0;
};

class EncoderEmulator final : public EdgeEventSource {
 public:
  static constexpr std::size_t kMaxBuffer = 1024;

  explicit EncoderEmulator(EncoderEmulatorOptions options = {});

  /// Moves the true angle to `angle` (rad) at time t (s), linearly from the last call.
  /// The first call sets the start without edges.
  void feed(double t, double angle);

  /// Events up to the last fed time; `timeout` is ignored (the caller advances time).
  std::size_t read(std::span<EdgeEvent> out, std::chrono::nanoseconds timeout) override;
  /// The true levels at the last fed time.
  LineLevels levels() override;
  /// From now on, each edge is lost with this probability (missed IRQs).
  void set_drop_probability(double p) { opt_.drop_probability = p; }

  [[nodiscard]] const EncoderEmulatorStats& stats() const { return stats_; }
  /// The true count at the last fed time (cell of the angle).
  [[nodiscard]] std::int64_t true_count() const { return cell_; }

 private:
  struct Queue {
    std::array<EdgeEvent, kMaxBuffer> ev{};
    std::size_t head = 0, size = 0;
    double last_true_t = -1e300;  // time of the newest queued edge (for type latency)
  };
  void emit(std::uint8_t line, double t_true, bool level);
  void edge(std::uint8_t line, double t_true, bool level);
  [[nodiscard]] static std::uint8_t state_of(std::int64_t cell);
  [[nodiscard]] bool index_of(std::int64_t cell) const;

  EncoderEmulatorOptions opt_;
  EncoderEmulatorStats stats_;
  std::array<Queue, 3> queues_{};
  bool started_ = false;
  double t_ = 0.0;
  double x_ = 0.0;  // angle in counts
  std::int64_t cell_ = 0;
  std::mt19937 rng_jitter_, rng_drop_, rng_bounce_;
};

}  // namespace twinspin::hw
