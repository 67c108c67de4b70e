// The daemon's learned state: what the filter has learnt about this rig — the 27 states
// with their covariance, theta^, the encoder tables, the accelerometer biases, the gyro
// temperature coefficients — saved to the state directory and loaded as the filter's prior at the next start.
//
// Format: a YAML text (readable with any YAML tool) whose last line is
// `checksum: <FNV-1a 64 of every byte before that line, hex>`; `format: 1` first. Written
// atomically: a temporary file in the same directory, fsync, rename over the old one,
// fsync of the directory — a crash leaves the old file or the new one, never a mix.
// Loading refuses (with the reason, never a crash) a missing or truncated checksum, a
// checksum mismatch (bit flips), another format version, another rig (its id: a serial
// number or a hash of the hardware config), or a file older than max_age.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fusion/encoder_harmonics.h"
#include "fusion/error_prior.h"
#include "fusion/frames.h"

namespace twinspin::daemon {

struct LearnedState {
  std::string rig_id;
  double saved_unix_s = 0.0;  // s since the epoch, when it was saved
  ErrorPrior prior;           // the model states with their covariance, theta, the accelerometer biases
  std::vector<EncoderHarmonic> encoder_a, encoder_b;
  Vec3 gyro_temp_coeff_a = Vec3::Zero(), gyro_temp_coeff_b = Vec3::Zero();  // rad/s/degC
};

inline constexpr int kStateFormat = 1;

/// FNV-1a, 64 bit.
std::uint64_t fnv1a64(const std::string& bytes);

/// The file's text (with its checksum line).
std::string serialise(const LearnedState& s);

/// Writes atomically (see above). Throws std::runtime_error naming the path and the
/// system call that failed.
void save_state(const std::string& path, const LearnedState& s);

/// Why a file was refused (for Health; `reason` has the words).
enum class LoadFailure { kNone, kNoFile, kCorrupt, kOtherFormat, kForeignRig, kTooOld };

struct LoadResult {
  std::optional<LearnedState> state;  // set when usable
  std::string reason;                 // why not (empty when usable; "no state file" when absent)
  LoadFailure failure = LoadFailure::kNone;
};

/// Loads and checks; now_unix_s and max_age_s (s) for the age check.
LoadResult load_state(const std::string& path, const std::string& rig_id, double now_unix_s, double max_age_s);
/// The same from text (`name` in messages).
LoadResult parse_state(const std::string& text, const std::string& name, const std::string& rig_id, double now_unix_s,
                       double max_age_s);

}  // namespace twinspin::daemon
