// An encoder calibration run in the daemon (MODEL.md §9): with the vehicle still,
// both tables turn at a constant rate for a given time while the raw encoder readings and
// the gyro on each table's axis (IMU A y, IMU B x, as twinspin-calibrate) feed an
// EncoderCalibrator per table; at the end the two fits are the new correction tables.
//
// The run counts from the moment the encoders show both tables at the commanded rate
// (mean rate over 1 s blocks within rate_tolerance), so the motor's start and whatever
// samples were queued before the change do not enter the fit. It fails — and says why —
// when the vehicle moves (the estimator's stillness test), when the rate is not reached
// within settle_timeout_s or is left later (a stall, a stop), when an IMU is missing for
// longer than max_gap_s, or when a fit is refused. Fixed size, no allocation per sample
// (solve() allocates its result once at the end). The caller turns the tables.
#pragma once

#include <cstdint>

#include "fusion/encoder_calibration.h"
#include "fusion/stillness_detector.h"
#include "fusion/synced_sample.h"

namespace twinspin::daemon {

struct CalibrationRunOptions {
  EncoderCalibrationOptions fit;   // harmonics, trend degree, min revolutions (duration: per run)
  double rate_tolerance = 0.1;     // |mean rate - commanded| <= this fraction of the commanded rate
  double block_s = 1.0;            // s, the mean-rate check's block
  double settle_timeout_s = 30.0;  // s of sample time to reach the rate (covers the queue's backlog)
  double max_gap_s = 1.0;          // s, longest stretch without a valid IMU row
};

enum class CalibrationState : std::uint8_t { kIdle, kRunning, kDone, kFailed };
enum class CalibrationFailure : std::uint8_t {
  kNone,
  kVehicleMoved,
  kRateNotReached,
  kRateLost,
  kFitRefused,
  kImuMissing,
  kCancelled,
};
[[nodiscard]] const char* to_string(CalibrationFailure f);

struct CalibrationStatus {
  CalibrationState state = CalibrationState::kIdle;
  CalibrationFailure failure = CalibrationFailure::kNone;
  bool at_rate = false;   // the tables reached the rate: the fit runs
  double progress = 0.0;  // 0..1 of the duration (from reaching the rate)
  double duration_s = 0.0;
  double table_rate = 0.0;                              // rad/s
  double measured_rate_a = 0.0, measured_rate_b = 0.0;  // rad/s, last block's mean from the encoders
  double residual_rms_a = 0.0, residual_rms_b = 0.0;    // rad, the fits' (done)
};

class EncoderCalibrationRun {
 public:
  /// Throws std::invalid_argument for fit options out of range (EncoderCalibrator).
  explicit EncoderCalibrationRun(const CalibrationRunOptions& options = {});

  /// Starts a run (the caller has asked the tables for `table_rate`, rad/s).
  void start(double duration_s, double table_rate);
  /// Ends a running run as failed (kCancelled); false when none runs.
  bool cancel() { return running() && fail(CalibrationFailure::kCancelled); }
  /// One sample with the estimator's stillness verdict. True when the run ended with this
  /// sample (status() says done or failed; on done, result_a/b hold the fits).
  bool add(const SyncedSample& s, const Stillness& still);

  [[nodiscard]] bool running() const { return status_.state == CalibrationState::kRunning; }
  [[nodiscard]] const CalibrationStatus& status() const { return status_; }
  [[nodiscard]] const EncoderCalibrationResult& result_a() const { return result_a_; }
  [[nodiscard]] const EncoderCalibrationResult& result_b() const { return result_b_; }
  /// The fit's refusal reason when it failed with kFitRefused ("" otherwise).
  [[nodiscard]] const char* fit_reason() const { return fit_reason_; }

 private:
  bool fail(CalibrationFailure why);
  bool finish();

  CalibrationRunOptions options_;
  CalibrationStatus status_;
  EncoderCalibrator cal_a_, cal_b_;
  EncoderCalibrationResult result_a_, result_b_;
  const char* fit_reason_ = "";
  bool have_prev_ = false;
  double t_start_ = 0.0, t_fit_ = 0.0, t_prev_ = 0.0, last_valid_t_ = 0.0;
  double prev_a_ = 0.0, prev_b_ = 0.0;                    // raw readings of the previous sample
  double unwrapped_a_ = 0.0, unwrapped_b_ = 0.0;          // rad, since the start
  double block_t_ = 0.0, block_a_ = 0.0, block_b_ = 0.0;  // the block's start
};

}  // namespace twinspin::daemon
