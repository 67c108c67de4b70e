#include "daemon/encoder_calibration_run.h"

#include <algorithm>
#include <cmath>

#include "fusion/frames.h"

namespace twinspin::daemon {

const char* to_string(CalibrationFailure f) {
  switch (f) {
    case CalibrationFailure::kNone: return "";
    case CalibrationFailure::kVehicleMoved: return "the vehicle moved";
    case CalibrationFailure::kRateNotReached: return "the tables did not reach the commanded rate";
    case CalibrationFailure::kRateLost: return "a table left the commanded rate";
    case CalibrationFailure::kFitRefused: return "the fit was refused";
    case CalibrationFailure::kImuMissing: return "an IMU was missing for too long";
    case CalibrationFailure::kCancelled: return "cancelled";
  }
  return "";
}

EncoderCalibrationRun::EncoderCalibrationRun(const CalibrationRunOptions& options)
    : options_(options), cal_a_(options.fit), cal_b_(options.fit) {}

void EncoderCalibrationRun::start(double duration_s, double table_rate) {
  status_ = CalibrationStatus{};
  status_.state = CalibrationState::kRunning;
  status_.duration_s = duration_s;
  status_.table_rate = table_rate;
  result_a_ = EncoderCalibrationResult{};
  result_b_ = EncoderCalibrationResult{};
  fit_reason_ = "";
  have_prev_ = false;
  unwrapped_a_ = unwrapped_b_ = 0.0;
  EncoderCalibrationOptions fit = options_.fit;
  fit.duration = duration_s;
  cal_a_ = EncoderCalibrator(fit);
  cal_b_ = EncoderCalibrator(fit);
}

bool EncoderCalibrationRun::fail(CalibrationFailure why) {
  status_.state = CalibrationState::kFailed;
  status_.failure = why;
  return true;
}

bool EncoderCalibrationRun::finish() {
  result_a_ = cal_a_.solve();
  result_b_ = cal_b_.solve();
  status_.residual_rms_a = result_a_.residual_rms;
  status_.residual_rms_b = result_b_.residual_rms;
  if (!result_a_.ok || !result_b_.ok) {
    fit_reason_ = !result_a_.ok ? result_a_.reason : result_b_.reason;
    return fail(CalibrationFailure::kFitRefused);
  }
  status_.progress = 1.0;
  status_.state = CalibrationState::kDone;
  return true;
}

bool EncoderCalibrationRun::add(const SyncedSample& s, const Stillness& still) {
  if (!running()) return false;
  if (still.window_full && !still.still) return fail(CalibrationFailure::kVehicleMoved);
  if (!have_prev_) {
    have_prev_ = true;
    t_start_ = block_t_ = last_valid_t_ = t_prev_ = s.t;
    prev_a_ = s.enc_a;
    prev_b_ = s.enc_b;
    block_a_ = block_b_ = 0.0;
    return false;
  }
  if (!(s.t > t_prev_) || !std::isfinite(s.enc_a) || !std::isfinite(s.enc_b)) return false;
  unwrapped_a_ += wrap_pi(s.enc_a - prev_a_);
  unwrapped_b_ += wrap_pi(s.enc_b - prev_b_);
  prev_a_ = s.enc_a;
  prev_b_ = s.enc_b;
  t_prev_ = s.t;
  if (s.valid_a && s.valid_b) last_valid_t_ = s.t;
  if (s.t - last_valid_t_ > options_.max_gap_s) return fail(CalibrationFailure::kImuMissing);

  if (s.t - block_t_ >= options_.block_s) {
    // One block's mean rates from the encoders (their harmonic error averages out over it
    // far below the tolerance at calibration rates).
    status_.measured_rate_a = (unwrapped_a_ - block_a_) / (s.t - block_t_);
    status_.measured_rate_b = (unwrapped_b_ - block_b_) / (s.t - block_t_);
    const double tol = options_.rate_tolerance * std::abs(status_.table_rate);
    const bool ok = std::abs(status_.measured_rate_a - status_.table_rate) <= tol &&
                    std::abs(status_.measured_rate_b - status_.table_rate) <= tol;
    block_t_ = s.t;
    block_a_ = unwrapped_a_;
    block_b_ = unwrapped_b_;
    if (!status_.at_rate) {
      if (ok) {
        status_.at_rate = true;
        t_fit_ = s.t;
      } else if (s.t - t_start_ > options_.settle_timeout_s) {
        return fail(CalibrationFailure::kRateNotReached);
      }
    } else if (!ok) {
      return fail(CalibrationFailure::kRateLost);
    }
  }
  if (!status_.at_rate) return false;
  // From the rate on: every sample into the fits (a missing IMU's row is skipped).
  if (s.valid_a) cal_a_.add(s.t - t_fit_, s.gyro_a.y(), s.enc_a);
  if (s.valid_b) cal_b_.add(s.t - t_fit_, s.gyro_b.x(), s.enc_b);
  status_.progress = std::min(1.0, (s.t - t_fit_) / status_.duration_s);
  if (s.t - t_fit_ >= status_.duration_s) return finish();
  return false;
}

}  // namespace twinspin::daemon
