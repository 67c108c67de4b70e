// Quadrature decoding from line levels (×4: every edge of A and B is a count), for edge
// events whose reported type cannot be trusted (libgpiod 1.6, edge_events.h):
//  * each event sets its line's level; the pair (A, B) goes through a Gray-code table:
//    one bit changed → ±1, none → a redundant event (bounce, a wrong type, or a lost edge
//    on that line), both → an illegal transition (counted; assumed ±2 in the last
//    direction of motion);
//  * reading the real levels (on_levels) resynchronises the state the same way;
//  * the index pulse latches the count: the first one sets the zero (angles are then
//    relative to the index), each later one must see the same count modulo
//    counts_per_rev, else the difference is reported as lost counts (and corrected when
//    resync_on_index) — index-to-index ≠ 10 000 is a fault to report, not to hide;
//  * angle_at(t) interpolates between edges, for sampling at the IMU instants.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "sensors/hw/angle_source.h"
#include "sensors/hw/edge_events.h"

namespace twinspin::hw {

struct QuadratureOptions {
  int counts_per_rev = 10000;                           // after ×4 decoding
  int index_tolerance_counts = 2;                       // the index edge comes a count apart in the two directions
  bool resync_on_index = true;                          // correct the count by a detected loss
  bool zero_at_index = true;                            // angles relative to the first index pulse once seen
  bool invert = false;                                  // count the other way (the encoder mounted mirrored)
  std::uint8_t line_a = 0, line_b = 1, line_index = 2;  // the source's line numbers
};

struct EncoderHealth {
  std::uint64_t edges = 0;                // events on A and B
  std::uint64_t redundant_edges = 0;      // the line's level did not change
  std::uint64_t illegal_transitions = 0;  // both A and B changed between two readings
  std::uint64_t resyncs = 0;              // level reads that corrected the state
  std::uint64_t index_pulses = 0;
  std::uint64_t lost_count_events = 0;  // index pulses at a count ≠ the first one's (mod N)
  std::uint64_t lost_counts = 0;        // sum of |error| at those pulses
  std::int64_t last_index_error = 0;    // counts, at the last index pulse
  bool index_seen = false;
};

class QuadratureDecoder final : public AngleSource {
 public:
  static constexpr std::size_t kHistory = 8192;  // edges kept for angle_at (0.8 s at 10 k edges/s)

  explicit QuadratureDecoder(QuadratureOptions options = {});

  /// Starts from the lines' levels (no count).
  void start(const LineLevels& levels);
  void on_event(const EdgeEvent& e);
  /// The real levels at l.t_ns, read after the events up to then were handled.
  void on_levels(const LineLevels& l);
  /// No event before t (s) is still to come: angle_at may answer up to t.
  void mark_complete(double t) { complete_until_ = t > complete_until_ ? t : complete_until_; }

  /// Count since start (or since the index when zero_at_index and it was seen).
  [[nodiscard]] std::int64_t count() const { return count_ - zero_; }
  [[nodiscard]] double angle() const;  // rad
  /// Angle (rad) at time t (s): interpolated between the edges around t; after the newest
  /// edge, extrapolated at the last rate but kept inside the current count. Empty when t
  /// is older than the history or later than mark_complete() said.
  [[nodiscard]] std::optional<double> angle_at(double t) const override;
  [[nodiscard]] double complete_until() const override { return complete_until_; }
  [[nodiscard]] const EncoderHealth& health() const { return health_; }
  [[nodiscard]] double radians_per_count() const;

 private:
  struct Edge {
    double t = 0.0;         // s
    double position = 0.0;  // counts: the boundary crossed, raw (before zero_)
  };
  void step(std::uint8_t new_state, double t);
  void on_index(bool level);
  [[nodiscard]] const Edge& edge(std::size_t i) const { return history_[(head_ + kHistory - size_ + i) % kHistory]; }

  QuadratureOptions opt_;
  EncoderHealth health_;
  std::uint8_t state_ = 0;  // (A << 1) | B
  bool index_level_ = false;
  int last_dir_ = 1;
  std::int64_t count_ = 0;
  std::int64_t zero_ = 0;
  std::int64_t index_ref_ = 0;  // raw count at the first index pulse
  double complete_until_ = -1e300;
  std::array<Edge, kHistory> history_{};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace twinspin::hw
