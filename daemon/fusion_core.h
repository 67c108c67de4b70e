// What the fusion thread does with each sample and each command, without threads or
// DDS: the estimator (TwinEstimator: the single EKF or the grid bank, as
// EstimatorOptions::bank selects; config/sim.yaml runs a bank of 16), the mode machine,
// the encoder calibration run, the body rate, the per-IMU health and the decimation of
// the outputs by sample time. Deterministic: the same samples give the same outputs
// whatever the clock (virtual or real time).
//
// Modes never rebuild the estimator: `mode.alignment` re-aligns it (TwinEstimator::realign,
// every learnt error estimate kept), `mode.autonomous` while aligning ends the alignment
// (finish_alignment, refused with its reason), `calibrate.encoders` turns the tables at a
// constant rate (TableLaws), fits the encoder tables and applies them
// (set_encoder_corrections) without a jump.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "daemon/backends.h"
#include "daemon/bus/messages.h"
#include "daemon/config.h"
#include "daemon/encoder_calibration_run.h"
#include "daemon/learned_state.h"
#include "daemon/mode_machine.h"
#include "fusion/twin_estimator.h"

namespace twinspin::daemon {

/// Where the core's messages go (DDS in the daemon, a recorder in tests).
class Outputs {
 public:
  virtual ~Outputs() = default;
  virtual void attitude(const twinspin_bus_Attitude& a) = 0;
  virtual void estimates(const twinspin_bus_ErrorEstimates& e) = 0;
  virtual void sample(const twinspin_bus_SyncedSample& s) = 0;
  /// Something worth a log line happened (a calibration run ended); rare.
  virtual void note(bool warning, const std::string& text) {
    (void)warning;
    (void)text;
  }
};

/// Per-IMU view for Health.
struct ImuView {
  std::uint8_t state = twinspin_bus_DEVICE_LOST;
  std::uint64_t samples = 0;
  std::uint64_t invalid = 0;
};

class FusionCore {
 public:
  /// `tables` turns the tables for a calibration run (nullptr: no motors, calibration refused).
  FusionCore(const EstimatorOptions& estimator, const PublishConfig& publish, const ModeOptions& modes,
             const CalibrationRunOptions& calibration, Outputs& out, TableLaws* tables);

  void on_sample(const SyncedSample& s, std::int64_t stamp_ns);
  CommandResult command(const CommandRequest& cmd, std::int64_t now_ns);
  void gnss_fix(std::int64_t now_ns) { modes_.gnss_fix(now_ns); }

  [[nodiscard]] Mode mode() const { return mode_; }
  [[nodiscard]] std::uint64_t gnss_fixes() const { return modes_.gnss_fixes(); }
  [[nodiscard]] ImuView imu(char which) const;
  [[nodiscard]] const TwinEstimator& estimator() const { return estimator_; }
  [[nodiscard]] const EstimatorStats& stats() const { return estimator_.stats(); }
  [[nodiscard]] std::uint64_t filter_steps() const { return estimator_.stats().filter_steps; }
  /// Pseudo-measurement updates since start (none while an IMU is missing).
  [[nodiscard]] std::uint64_t pseudo_updates() const { return estimator_.stats().pseudo_updates; }
  [[nodiscard]] double mean_nis() const;
  [[nodiscard]] double last_t() const { return last_t_; }
  [[nodiscard]] std::uint64_t samples() const { return samples_; }
  [[nodiscard]] const CalibrationStatus& calibration() const { return calibration_.status(); }
  /// What the estimator has learnt, with the encoder tables and temperature coefficients in
  /// use, for the state file (fixed size, no allocation).
  [[nodiscard]] LearnedSnapshot snapshot() const;
  /// The Health sections the core knows (alignment, calibration).
  void fill_health(twinspin_bus_Health& h) const;

 private:
  struct ImuTrack {
    std::uint64_t samples = 0, invalid = 0;
    double last_valid_t = -1e300, last_invalid_t = -1e300;
  };
  static void track(ImuTrack& imu, bool valid, double t);
  [[nodiscard]] EstimatorView view() const;
  CommandResult act(CommandResult r, std::int64_t now_ns);
  void calibration_ended();

  PublishConfig publish_;
  Outputs& out_;
  TableLaws* tables_;
  ModeMachine modes_;
  TwinEstimator estimator_;
  double heading_sigma_;  // rad, for a heading given with mode.alignment
  EncoderCalibrationRun calibration_;
  Estimate estimate_;
  Mode mode_ = Mode::kAlignment;
  Quat q_prev_ = Quat::Identity();
  double t_prev_ = 0.0;
  bool have_prev_ = false;
  Vec3 omega_nb_b_ = Vec3::Zero();
  std::int64_t last_attitude_slot_ = -1, last_estimates_slot_ = -1;
  std::uint64_t seq_attitude_ = 0, seq_estimates_ = 0, seq_samples_ = 0;
  std::uint64_t samples_ = 0;
  double last_t_ = 0.0;
  ImuTrack imu_a_, imu_b_;
};

/// The core's options from the daemon's configuration.
ModeOptions mode_options(const DaemonConfig& c);
CalibrationRunOptions calibration_options(const DaemonConfig& c);

}  // namespace twinspin::daemon
