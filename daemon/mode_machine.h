// The mode logic: alignment -> autonomous (when levelling ends), autonomous <-> gnss_aided
// (on command, only while GNSS fixes arrive; back to autonomous when they stop), and a
// commanded re-alignment with a given heading (only while the vehicle is still). Every
// command gets an answer: accepted or not, and why. Pure logic, no I/O.
#pragma once

#include <cstdint>
#include <string>

#include "fusion/error_filter_options.h"  // kDeg
#include "fusion/estimate.h"

namespace twinspin::daemon {

struct ModeOptions {
  double gnss_timeout_s = 2.0;     // a fix older than this does not count
  double still_rate = 0.5 * kDeg;  // rad/s: alignment is refused above this body rate
  double default_heading = 0.0;    // rad, for mode.alignment without a heading
};

struct CommandRequest {
  std::string name;  // mode.alignment | mode.autonomous | mode.gnss_aided
  bool has_heading = false;
  double heading = 0.0;  // rad
};

struct CommandResult {
  bool accepted = false;
  std::string reason;
  bool restart_alignment = false;  // the caller restarts levelling with `heading`
  double heading = 0.0;            // rad
};

/// What the machine needs to know about the estimator when a command arrives.
struct EstimatorView {
  Mode mode = Mode::kAlignment;  // the estimator's own mode (alignment while levelling)
  double body_rate = 0.0;        // rad/s, |omega_nb_b| now
  double level_remaining_s = 0;  // s of levelling still to go (alignment only)
};

class ModeMachine {
 public:
  explicit ModeMachine(const ModeOptions& options) : options_(options) {}

  /// A GNSS fix arrived at CLOCK_MONOTONIC time now_ns.
  void gnss_fix(std::int64_t now_ns);
  [[nodiscard]] std::uint64_t gnss_fixes() const { return fixes_; }

  CommandResult handle(const CommandRequest& cmd, const EstimatorView& est, std::int64_t now_ns);

  /// The mode to publish, given the estimator's mode; leaves gnss_aided when the fixes
  /// stopped (`left_gnss` set true once then).
  Mode update(Mode estimator_mode, std::int64_t now_ns, bool* left_gnss = nullptr);

 private:
  [[nodiscard]] bool fixes_fresh(std::int64_t now_ns) const;

  ModeOptions options_;
  bool gnss_requested_ = false;
  std::uint64_t fixes_ = 0;
  std::int64_t last_fix_ns_ = 0;
};

}  // namespace twinspin::daemon
