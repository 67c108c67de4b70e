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
// (set_encoder_corrections) without a jump. GNSS fixes (from the bus, or the simulator's
// with their sample time) are checked, counted and given to the estimator (add_gnss) only
// while `mode.gnss_aided` is requested; the published mode is the estimator's. An output
// that throws (a DDS write error) is counted (output_errors(), Health write_errors) and
// the sample goes on to the filter.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include "daemon/backends.h"
#include "daemon/bus/messages.h"
#include "daemon/bus/ros_imu.h"
#include "daemon/config.h"
#include "daemon/encoder_calibration_run.h"
#include "daemon/gnss_intake.h"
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
  /// The ROS 2 Imu's content (publish.ros); ignored by default.
  virtual void imu(const bus::ImuOutput& m) { (void)m; }
  /// A fix the core took (with the samples, publish.samples); default: none kept.
  virtual void gnss(const twinspin_bus_GnssSample& g) { (void)g; }
  /// Something worth a log line happened (a calibration run ended); rare.
  virtual void note(bool warning, const std::string& text) {
    (void)warning;
    (void)text;
  }
};

/// The core's GNSS counters (the estimator's are in EstimatorStats::gnss_*).
struct GnssCounters {
  std::uint64_t received = 0;  // every fix offered
  std::uint64_t invalid = 0;   // refused: not finite, absurd sigma, no time base, far from the samples' time
  std::uint64_t unused = 0;    // valid, but gnss_aided not requested: not given to the estimator
  std::uint64_t future = 0;    // bus fixes stamped after the receiving clock (gnss_intake.h)
  std::uint64_t stale = 0;     // bus fixes older than gnss_input.max_age_s on arrival
  std::uint64_t speed = 0;     // fixes faster than gnss_input.max_speed_mps
  double last_t = 0.0;         // s, sample time of the last valid fix
  bool any = false;            // a valid fix arrived
};

/// A simulator fix whose sample time is further than this from the newest sample is invalid, s.
inline constexpr double kMaxGnssTimeOffset = 10.0;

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

  /// One sample; `seq` is its number from its source (the sensor thread's count), which the
  /// published sample carries: a sample lost before the core shows as a gap there.
  void on_sample(const SyncedSample& s, std::int64_t stamp_ns, std::uint64_t seq) {
    finish_sample(s, stamp_ns, publish_first(s, stamp_ns, seq));
  }
  /// The same, numbered by the core's own count (a source that loses nothing on the way).
  void on_sample(const SyncedSample& s, std::int64_t stamp_ns) { on_sample(s, stamp_ns, samples_); }
  /// on_sample() in two halves (TwinEstimator's "Publish first"), so that the first can run
  /// in the sensor thread (FusionThread::publish_first). publish_first(): counts the sample,
  /// integrates it and publishes what is due of the attitude, the ROS Imu and the sample;
  /// returns whether the estimator placed it. finish_sample(s, stamp_ns, placed): its
  /// filter step, the calibration run, the mode, the estimates. Each publish_first() is
  /// followed by its finish_sample() before the next sample's publish_first() (a sample
  /// whose finish_sample() never comes, dropped by the queue, gets its filter step from the
  /// estimator when the next is integrated; its calibration and estimates are skipped).
  bool publish_first(const SyncedSample& s, std::int64_t stamp_ns, std::uint64_t seq);
  void finish_sample(const SyncedSample& s, std::int64_t stamp_ns, bool placed);
  /// A command, judged at the newest sample's time.
  CommandResult command(const CommandRequest& cmd);
  /// Sample seconds per CLOCK_MONOTONIC second of the sample stamps (the backend's
  /// time_scale: 1 real time, k paced k times faster, 0 virtual clock: stamps carry no
  /// sample time, bus fixes are then invalid). Default 1.
  void set_time_scale(double scale) { time_scale_ = scale; }
  /// The bounds on fixes (gnss_input:); default GnssLimits{}.
  void set_gnss_limits(const GnssLimits& limits) { gnss_limits_ = limits; }
  /// GNSS_SOURCE_* written into the published fixes (GnssSample.source); default none.
  void set_gnss_source(std::uint8_t source) { gnss_source_ = source; }
  /// A fix from the bus received at now_ns (CLOCK_MONOTONIC): refused and counted when its
  /// stamp is in the future or too old (check_stamp); else its stamp goes onto the samples'
  /// time base through the newest sample's (t, stamp_ns), then as gnss(). False when refused.
  bool gnss_fix(const twinspin_bus_GnssFix& f, std::int64_t now_ns);
  /// A fix on the samples' time base (fix.t; the simulator's): refused and counted when
  /// check_fix refuses it (invalid: a number not finite, sigma_v not in (0, kMaxGnssSigmaV],
  /// sigma_p negative or not finite (NaN allowed: not reported); speed), there is no sample
  /// yet or fix.t is further than kMaxGnssTimeOffset from the newest sample (invalid); given
  /// to the estimator only while gnss_aided is requested. False when refused.
  bool gnss(const GnssFix& fix);

  [[nodiscard]] Mode mode() const { return mode_; }
  [[nodiscard]] const GnssCounters& gnss_counters() const { return gnss_; }
  [[nodiscard]] bool gnss_requested() const { return modes_.gnss_requested(); }
  [[nodiscard]] ImuView imu(char which) const;
  [[nodiscard]] const TwinEstimator& estimator() const { return estimator_; }
  /// Steps the grid bank's filters through runner (TwinEstimator::set_bank_runner).
  void set_bank_runner(RangeRunner* runner) { estimator_.set_bank_runner(runner); }
  [[nodiscard]] EstimatorStats stats() const { return estimator_.stats(); }
  [[nodiscard]] std::uint64_t filter_steps() const { return estimator_.stats().filter_steps; }
  /// Pseudo-measurement updates since start (none while an IMU is missing).
  [[nodiscard]] std::uint64_t pseudo_updates() const { return estimator_.stats().pseudo_updates; }
  [[nodiscard]] double mean_nis() const;
  [[nodiscard]] double last_t() const { return last_t_; }
  [[nodiscard]] std::uint64_t samples() const { return samples_; }
  /// Outputs that threw (each counted once, the sample processed all the same).
  [[nodiscard]] std::uint64_t output_errors() const { return output_errors_; }
  [[nodiscard]] const CalibrationStatus& calibration() const { return calibration_.status(); }
  /// What the estimator has learnt, with the encoder tables and temperature coefficients in
  /// use, for the state file (fixed size, no allocation).
  [[nodiscard]] LearnedSnapshot snapshot() const;
  /// The Health sections the core knows (alignment, calibration, gnss, estimator).
  void fill_health(twinspin_bus_Health& h) const;

 private:
  struct ImuTrack {
    std::uint64_t samples = 0, invalid = 0;
    double last_valid_t = -1e300, last_invalid_t = -1e300;
  };
  static void track(ImuTrack& imu, bool valid, double t);
  [[nodiscard]] EstimatorView view() const;
  CommandResult act(CommandResult r);
  /// The mode machine's clock: the newest sample time, ns.
  [[nodiscard]] std::int64_t clock_ns() const { return std::llround(last_t_ * 1e9); }
  void end_gnss();
  /// Counts a refused fix by its verdict; false.
  bool refuse(GnssVerdict v);
  void calibration_ended();
  /// Calls one output; counts and notes (the first, then every 1000th) what it throws.
  template <class F>
  void emit(const char* what, F&& write);

  PublishConfig publish_;
  Outputs& out_;
  TableLaws* tables_;
  ModeMachine modes_;
  TwinEstimator estimator_;
  double heading_sigma_;  // rad, for a heading given with mode.alignment
  double gnss_timeout_s_;
  EncoderCalibrationRun calibration_;
  Estimate estimate_;
  Mode mode_ = Mode::kAlignment;
  Vec3 omega_nb_b_ = Vec3::Zero();
  /// The ROS Imu's content at the newest sample: its early attitude (the Attitude's), rates
  /// and specific force, their sigma from the last estimate.
  [[nodiscard]] bus::ImuOutput imu_output(const AttitudeEstimate& a, std::int64_t stamp_ns) const;

  std::int64_t last_attitude_slot_ = -1, last_estimates_slot_ = -1, last_imu_slot_ = -1;
  double sample_dt_ = 0.0;  // s, the last interval between samples (the white noise's bandwidth)
  std::uint64_t seq_attitude_ = 0, seq_estimates_ = 0, seq_fixes_ = 0;
  std::uint8_t gnss_source_ = 0;
  std::uint64_t samples_ = 0;
  std::uint64_t output_errors_ = 0;
  double last_t_ = 0.0;
  std::int64_t last_stamp_ns_ = 0;
  double time_scale_ = 1.0;
  GnssLimits gnss_limits_;
  GnssCounters gnss_;
  ImuTrack imu_a_, imu_b_;
};

/// The core's options from the daemon's configuration.
ModeOptions mode_options(const DaemonConfig& c);
CalibrationRunOptions calibration_options(const DaemonConfig& c);

}  // namespace twinspin::daemon
