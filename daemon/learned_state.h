// The daemon's persisted learned state: what the filter has learnt about this rig
// (the 27 states and their covariance, theta^, the accelerometer biases: fusion/error_prior.h),
// the encoder tables of the last calibration run and the gyro temperature coefficients in
// use, saved with daemon/state_file.h (YAML, format version, checksum, atomic rename)
// to the state directory — periodically and at shutdown — and loaded at the next start
// as the filters' prior when valid. A corrupt file, one from another rig (its id: the
// configured serial or a hash of the rig's configuration), one too old or in another
// format is ignored with a warning: the filters start from Table 1.
//
// Threads: the fusion thread takes a Snapshot (fixed size, no allocation) between two
// batches of samples and hands it to the StateSaver's own thread, which serialises and
// writes it; the fusion thread never waits for the disk (a save still in progress makes
// it skip that one). At shutdown the last snapshot is written and waited for.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <spdlog/logger.h>

#include "daemon/config.h"
#include "daemon/state_file.h"
#include "fusion/encoder_harmonics.h"
#include "fusion/error_prior.h"

namespace twinspin::daemon {

/// What the fusion thread hands to the saver.
struct LearnedSnapshot {
  ErrorPrior prior;
  EncoderCorrection encoder_a, encoder_b;
  Vec3 gyro_temp_coeff_a = Vec3::Zero(), gyro_temp_coeff_b = Vec3::Zero();  // rad/s/degC
  double t = 0.0;                                                           // s, sample time of the snapshot
};

/// What happened to the prior at start (Health.state.prior: twinspin_bus_PRIOR_*).
struct PriorStatus {
  std::uint8_t code = 0;  // PRIOR_OFF
  std::string path;       // the state file ("" when off)
  std::string text;       // for the log and twinspinctl: "loaded from ...", or why not
  double age_s = 0.0;     // of the loaded prior
};

/// The rig's id: state.rig_id when configured, else a hash of what defines the rig in the
/// configuration (the simulator's seed, errors and encoder errors; the replayed file).
std::string rig_id(const DaemonConfig& c);

/// The state file: state.file, or $STATE_DIRECTORY/learned.yaml (systemd's StateDirectory=),
/// or /var/lib/twinspin/learned.yaml when that directory exists; "" when persistence is off
/// or there is no state directory (`why` says which).
std::string state_path(const StateConfig& s, const char* state_directory_env, std::string& why);

/// The estimator options to start with: `c.estimator` with the prior of the state file at
/// `path` when it is valid (aged by its age; its encoder tables replace the config's),
/// else unchanged. `status` says which, and why.
EstimatorOptions startup_options(const DaemonConfig& c, const std::string& path, double now_unix_s,
                                 PriorStatus& status);

/// The file's content for a snapshot.
LearnedState to_learned_state(const LearnedSnapshot& s, const std::string& rig, double now_unix_s);

/// Wall clock, s since the epoch.
double unix_now_s();

/// Writes snapshots in a thread of its own.
class StateSaver {
 public:
  StateSaver(std::string path, std::string rig, std::shared_ptr<spdlog::logger> log);
  ~StateSaver();
  StateSaver(const StateSaver&) = delete;
  StateSaver& operator=(const StateSaver&) = delete;

  /// Hands over a snapshot without waiting: false (nothing taken) while the saver is busy
  /// taking the previous one.
  bool offer(const LearnedSnapshot& s);
  /// Writes `s` and waits until it is on disk (shutdown); true when it was written.
  bool save_now(const LearnedSnapshot& s);

  [[nodiscard]] std::uint64_t saves() const { return saves_.load(); }
  [[nodiscard]] std::uint64_t failures() const { return failures_.load(); }
  [[nodiscard]] double last_duration_s() const { return last_duration_s_.load(); }
  [[nodiscard]] double last_t() const { return last_t_.load(); }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  void run();
  bool write(const LearnedSnapshot& s);

  std::string path_, rig_;
  std::shared_ptr<spdlog::logger> log_;
  std::mutex mutex_;
  std::condition_variable wake_, written_;
  LearnedSnapshot pending_;
  bool have_pending_ = false, stop_ = false;
  std::uint64_t requested_ = 0, done_ = 0;  // under mutex_
  std::atomic<std::uint64_t> saves_{0}, failures_{0};
  std::atomic<double> last_duration_s_{0.0}, last_t_{0.0};
  std::thread thread_;
};

}  // namespace twinspin::daemon
