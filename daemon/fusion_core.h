// What the fusion thread does with each sample and each command, without threads or
// DDS: the estimator (TwinEstimator: the single EKF or the grid bank, as
// EstimatorOptions::bank selects; config/sim.yaml runs a bank of 16), the mode machine,
// the body rate, the per-IMU health and the decimation of the outputs by sample time. Deterministic: the same
// samples give the same outputs whatever the clock (virtual or real time).
#pragma once

#include <cstdint>
#include <optional>

#include "daemon/bus/messages.h"
#include "daemon/config.h"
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
};

/// Per-IMU view for Health.
struct ImuView {
  std::uint8_t state = twinspin_bus_DEVICE_LOST;
  std::uint64_t samples = 0;
  std::uint64_t invalid = 0;
};

class FusionCore {
 public:
  FusionCore(const EstimatorOptions& estimator, const PublishConfig& publish, const ModeOptions& modes, Outputs& out);

  void on_sample(const SyncedSample& s, std::int64_t stamp_ns);
  CommandResult command(const CommandRequest& cmd, std::int64_t now_ns);
  void gnss_fix(std::int64_t now_ns) { modes_.gnss_fix(now_ns); }

  [[nodiscard]] Mode mode() const { return mode_; }
  [[nodiscard]] std::uint64_t gnss_fixes() const { return modes_.gnss_fixes(); }
  [[nodiscard]] ImuView imu(char which) const;
  [[nodiscard]] const EstimatorStats& stats() const { return estimator_->stats(); }
  /// Filter steps since start, over every re-alignment.
  [[nodiscard]] std::uint64_t filter_steps() const { return steps_before_ + estimator_->stats().filter_steps; }
  /// Pseudo-measurement updates since start (none while an IMU is missing).
  [[nodiscard]] std::uint64_t pseudo_updates() const { return pseudo_before_ + estimator_->stats().pseudo_updates; }
  [[nodiscard]] double mean_nis() const;
  [[nodiscard]] double last_t() const { return last_t_; }
  [[nodiscard]] std::uint64_t samples() const { return samples_; }

 private:
  void restart(double heading);
  struct ImuTrack {
    std::uint64_t samples = 0, invalid = 0;
    double last_valid_t = -1e300, last_invalid_t = -1e300;
  };
  static void track(ImuTrack& imu, bool valid, double t);

  EstimatorOptions options_;
  PublishConfig publish_;
  Outputs& out_;
  ModeMachine modes_;
  std::optional<TwinEstimator> estimator_;
  Estimate estimate_;
  Mode mode_ = Mode::kAlignment;
  Quat q_prev_ = Quat::Identity();
  double t_prev_ = 0.0;
  bool have_prev_ = false;
  Vec3 omega_nb_b_ = Vec3::Zero();
  double align_start_t_ = -1.0;  // first sample time of the current alignment; < 0 until a sample
  std::int64_t last_attitude_slot_ = -1, last_estimates_slot_ = -1;
  std::uint64_t seq_attitude_ = 0, seq_estimates_ = 0, seq_samples_ = 0;
  std::uint64_t samples_ = 0, steps_before_ = 0, pseudo_before_ = 0;
  double nis_before_ = 0.0;
  double last_t_ = 0.0;
  ImuTrack imu_a_, imu_b_;
};

}  // namespace twinspin::daemon
