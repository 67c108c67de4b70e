// When the alignment of MODEL.md §8 may end (twin_estimator.h runs it): the vehicle still
// (stillness_detector.h), at least the levelling time gone, and the tilt sigma below its
// limit (a fit of the accelerometer biases is used only when their sigmas are below theirs)
// — or on command, which is refused while the vehicle moves.
#pragma once

#include <cstdint>

#include "fusion/stillness_detector.h"
#include "fusion/units.h"

namespace twinspin {

struct AlignmentOptions {
  /// End the alignment by itself once the conditions hold; false: only on command.
  bool finish_automatically = true;
  /// Largest 1-sigma of pitch and roll at the end, rad (default 0.3 deg: the
  /// accelerometer-mean levelling with Table 1's 0.05 m/s^2 bias meets it, 0.29 deg).
  double max_tilt_sigma = 0.3 * kDeg;
  /// Largest 1-sigma of any accelerometer bias for the fit of the biases
  /// (EstimatorOptions::align_accelerometers) to be used, m/s^2 (Table 1 after turn-on:
  /// 0.05); a worse fit leaves the biases at their prior and the mean levelling stands.
  double max_accel_bias_sigma = 0.05;
  /// The stillness test; its noise densities default to the filter's gyro noise and the
  /// accelerometer noise of the estimator options when left at 0.
  StillnessOptions still{.window = 2.0, .rate_density = 0.0, .force_density = 0.0};
};

/// What an alignment waits for. Only the first three block a commanded end
/// (TwinEstimator::finish_alignment()); kReady: it may end now.
enum class AlignmentWait : std::uint8_t {
  kReady,
  kNotAligning,
  kStillnessUnknown,  // the stillness window is not full
  kVehicleMoving,
  kLevelling,  // less than the levelling time of still data
  kTiltSigma,  // the tilt 1-sigma above its limit
};

/// The words for people: "ready", "not aligning", "stillness not yet known", ...
[[nodiscard]] constexpr const char* alignment_wait_text(AlignmentWait w) {
  switch (w) {
    case AlignmentWait::kReady: return "ready";
    case AlignmentWait::kNotAligning: return "not aligning";
    case AlignmentWait::kStillnessUnknown: return "stillness not yet known";
    case AlignmentWait::kVehicleMoving: return "vehicle moving";
    case AlignmentWait::kLevelling: return "levelling";
    case AlignmentWait::kTiltSigma: return "tilt sigma above limit";
  }
  return "unknown";
}

/// Where an alignment stands (TwinEstimator::alignment()).
struct AlignmentProgress {
  bool aligning = false;          // the estimator is in its alignment
  bool still = false;             // the vehicle is still (over the stillness window)
  bool still_known = false;       // the stillness window is full
  double elapsed = 0.0;           // s of still data in the current alignment
  double tilt_sigma = 0.0;        // rad, the larger of the pitch and roll sigmas now
  double accel_bias_sigma = 0.0;  // m/s^2, the largest accelerometer-bias sigma (0: not fitted, or the fit not better
                                  // than the mean levelling)
  double rate_rms = 0.0;          // rad/s, body rate over the stillness window
  AlignmentWait waiting_for = AlignmentWait::kLevelling;
};

/// The answer to a request to end the alignment.
struct AlignmentVerdict {
  bool finished = false;
  const char* reason = "";  // why not, when refused
};

}  // namespace twinspin
