// The mode logic: alignment -> autonomous (when the estimator's alignment ends, by itself
// or on `mode.autonomous`), autonomous <-> gnss_aided (requested on command, only while
// GNSS fixes arrive; the published mode is the estimator's, gnss_aided only while it uses
// the fixes; the request ends when the estimator falls back or the fixes stop), a commanded re-alignment (only while
// the vehicle is still; the estimator keeps what it has learnt) and the start of an encoder calibration run. Every
// command gets an answer: accepted or not, and why. The machine checks the arguments and the state; the caller
// (FusionCore) carries out the action and may still refuse it with the estimator's reason. Pure logic, no I/O.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "fusion/alignment_options.h"
#include "fusion/error_filter_options.h"  // kDeg
#include "fusion/estimate.h"

namespace twinspin::daemon {

struct ModeOptions {
  double gnss_timeout_s = 2.0;        // a fix older than this does not count (the caller's time base)
  double still_rate = 0.5 * kDeg;     // rad/s: alignment and calibration are refused above this body rate
  double heading_sigma = 1.0 * kDeg;  // rad, 1-sigma of a heading given with mode.alignment
  /// calibrate.encoders without arguments, and the limits of its arguments.
  double calibration_duration_s = 600.0;
  double calibration_rate = 36.0 * kDeg;  // rad/s
  double min_revolutions = 5.0;           // duration x rate must give at least this many
};

struct CommandRequest {
  std::string name;  // mode.alignment | mode.autonomous | mode.gnss_aided | calibrate.encoders
  bool has_heading = false;
  double heading = 0.0;     // rad
  double duration_s = 0.0;  // calibrate.encoders; 0 = ModeOptions default
  double table_rate = 0.0;  // rad/s, calibrate.encoders; 0 = ModeOptions default
};

/// What the caller does with an accepted command.
/// kEndGnss: stop giving the estimator fixes and end its aided mode (mode.autonomous).
enum class Action { kNone, kRealign, kFinishAlignment, kCalibrateEncoders, kCancelCalibration, kEndGnss };

struct CommandResult {
  bool accepted = false;
  std::string reason;
  Action action = Action::kNone;
  std::optional<double> heading;  // rad, kRealign: the new heading (none: keep the current one)
  double duration_s = 0.0;        // kCalibrateEncoders
  double table_rate = 0.0;        // rad/s, kCalibrateEncoders
};

/// What the machine needs to know about the estimator when a command arrives.
struct EstimatorView {
  Mode mode = Mode::kAlignment;       // the estimator's own mode (alignment while aligning)
  double body_rate = 0.0;             // rad/s, |omega_nb_b| now
  AlignmentProgress alignment;        // also the stillness (still_known, still, rate_rms) in every mode
  bool calibrating = false;           // an encoder calibration run is on
  double calibration_progress = 0.0;  // 0..1
  bool tables = true;                 // there are tables to turn (a motor backend)
};

class ModeMachine {
 public:
  explicit ModeMachine(const ModeOptions& options) : options_(options) {}

  /// A (valid) GNSS fix arrived at time now_ns. All times of the machine are on one time
  /// base of the caller's (FusionCore: the samples' time, in ns).
  void gnss_fix(std::int64_t now_ns);
  [[nodiscard]] std::uint64_t gnss_fixes() const { return fixes_; }
  /// mode.gnss_aided was accepted and has not ended: the caller gives the estimator fixes.
  [[nodiscard]] bool gnss_requested() const { return gnss_requested_; }

  CommandResult handle(const CommandRequest& cmd, const EstimatorView& est, std::int64_t now_ns);

  /// The mode to publish: the estimator's (gnss_aided only while it uses fixes). Ends the
  /// gnss_aided request (`left_gnss` set true once then) when the estimator, aided since
  /// the request, falls back to autonomous (no accepted fix for its gnss.timeout_s), or
  /// when no fix arrived for gnss_timeout_s (also before the estimator started aiding).
  Mode update(Mode estimator_mode, std::int64_t now_ns, bool* left_gnss = nullptr);

 private:
  [[nodiscard]] bool fixes_fresh(std::int64_t now_ns) const;

  ModeOptions options_;
  bool gnss_requested_ = false;
  bool gnss_aided_seen_ = false;  // the estimator was aided since the request
  std::uint64_t fixes_ = 0;
  std::int64_t last_fix_ns_ = 0;
};

/// Why the vehicle does not count as still ("the vehicle is moving (...)"), or "" when it
/// does; with require_known an unknown stillness (its window not yet full) does not count.
std::string not_still(const EstimatorView& est, double still_rate, bool require_known);

}  // namespace twinspin::daemon
