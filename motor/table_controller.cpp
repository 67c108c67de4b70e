#include "motor/table_controller.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "fusion/units.h"

namespace twinspin::motor {

const char* to_string(TableState s) {
  switch (s) {
    case TableState::kIdle: return "idle";
    case TableState::kHoming: return "homing";
    case TableState::kRunning: return "running";
    case TableState::kStalled: return "stalled";
    case TableState::kHomingFailed: return "homing_failed";
    case TableState::kFault: return "fault";
  }
  return "?";
}

TableController::TableController(StepGenerator& generator, TableControllerOptions options,
                                 std::shared_ptr<spdlog::logger> log)
    : gen_(generator),
      opt_(std::move(options)),
      log_(std::move(log)),
      profile_(opt_.law, opt_.limits),
      step_angle_(2.0 * std::numbers::pi / opt_.steps_per_rev * (opt_.reverse ? -1.0 : 1.0)) {}

double TableController::commanded_angle() const {
  return angle_at_sync_ + static_cast<double>(gen_.position() - steps_at_sync_) * step_angle_;
}

void TableController::command(double rate_rad_s) { gen_.set_rate(rate_rad_s / step_angle_); }

void TableController::halt(TableState state, const std::string& why) {
  gen_.set_rate(0.0);
  gen_.enable(false);
  status_.state = state;
  status_.message = why;
  if (log_) log_->error("{}: {}", opt_.name, why);
}

void TableController::start(const EncoderReading& r, bool home) {
  status_ = {};
  if (!std::isfinite(r.angle) || !std::isfinite(r.t)) {
    ++status_.bad_readings;
    halt(TableState::kFault, "not started: the encoder reading is not finite");
    return;
  }
  if (const std::string f = gen_.fault(); !f.empty()) {
    halt(TableState::kFault, "not started: step generator: " + f);
    return;
  }
  status_.t = r.t;
  gen_.set_rate(0.0);
  gen_.enable(true);
  steps_at_sync_ = gen_.position();
  angle_at_sync_ = r.angle;
  stall_since_ = -1.0;
  bad_since_ = -1.0;
  last_t_ = r.t;
  if (home || !r.index_seen) {
    status_.state = TableState::kHoming;
    homing_started_ = r.t;
    command(opt_.homing_rate_rad_s);
    return;
  }
  begin_law(r);
}

void TableController::begin_law(const EncoderReading& r) {
  // The encoder is the truth from here: commanded angle re-based on it.
  steps_at_sync_ = gen_.position();
  angle_at_sync_ = r.angle;
  profile_.reset(r.t, r.angle, status_.state == TableState::kHoming ? opt_.homing_rate_rad_s : 0.0);
  status_.state = TableState::kRunning;
  stall_since_ = -1.0;
}

void TableController::set_law(const ModulationLaw& law, const EncoderReading& r) {
  opt_.law = law;
  const Reference ref = status_.reference;
  profile_ = TableProfile(law, opt_.limits);
  if (status_.state != TableState::kRunning) return;
  // The rate ramps onto the new law's, then the law continues from the angle reached (its
  // own zero would pull the table back over the turns a constant rate has made, and
  // catching up the ramp's lost angle would overshoot the new rate).
  profile_.change_law(r.t, ref.angle, ref.rate);
}

void TableController::stop() {
  gen_.set_rate(0.0);
  gen_.enable(false);
  status_.state = TableState::kIdle;
}

void TableController::update(const EncoderReading& r) {
  if (status_.state != TableState::kHoming && status_.state != TableState::kRunning)
    return;  // the status keeps the time and angles of the stop
  if (const std::string f = gen_.fault(); !f.empty()) {
    halt(TableState::kFault, "step generator: " + f);
    return;
  }
  if (!std::isfinite(r.t)) {
    ++status_.bad_readings;
    halt(TableState::kFault, "encoder reading without a finite time: stopped");
    return;
  }
  if (!std::isfinite(r.angle)) {  // skipped: the last command stands, for stall_time_s at most
    ++status_.bad_readings;
    if (bad_since_ < 0.0) bad_since_ = r.t;
    if (r.t - bad_since_ >= opt_.stall_time_s) {
      halt(TableState::kFault, fmt::format("encoder angle not finite for {:.2f} s ({} readings): stopped",
                                           r.t - bad_since_, status_.bad_readings));
    }
    return;
  }
  bad_since_ = -1.0;
  status_.t = r.t;
  status_.encoder_angle = r.angle;

  bool homing = status_.state == TableState::kHoming;
  if (homing && r.index_seen) {  // the decoder's zero is the index now: re-base and run the law
    if (log_) log_->info("{}: index found, running the law", opt_.name);
    begin_law(r);
    homing = false;
  } else if (homing && r.t - homing_started_ > opt_.homing_timeout_s) {
    halt(TableState::kHomingFailed,
         fmt::format("no index pulse within {:.1f} s of homing at {:.2f} deg/s: encoder index not wired or broken",
                     opt_.homing_timeout_s, opt_.homing_rate_rad_s / kDeg));
    return;
  }

  // Stall: the steps went out but the table did not follow.
  status_.commanded_angle = commanded_angle();
  status_.following_error = status_.commanded_angle - r.angle;
  status_.peak_following_error = std::max(status_.peak_following_error, std::abs(status_.following_error));
  if (std::abs(status_.following_error) > opt_.stall_threshold_rad) {
    if (stall_since_ < 0.0) stall_since_ = r.t;
    if (r.t - stall_since_ >= opt_.stall_time_s) {
      ++status_.stalls;
      halt(TableState::kStalled,
           fmt::format("stalled: commanded {:.2f} deg, encoder {:.2f} deg, apart by more than {:.2f} deg for {:.2f} s",
                       status_.commanded_angle / kDeg, r.angle / kDeg, opt_.stall_threshold_rad / kDeg,
                       r.t - stall_since_));
      return;
    }
  } else {
    stall_since_ = -1.0;
  }

  if (homing) {
    command(opt_.homing_rate_rad_s);
    last_t_ = r.t;
    return;
  }
  status_.reference = profile_.update(r.t);
  // Correction: only what is beyond the dead band, slowly, and limited.
  const double e = status_.reference.angle - r.angle;
  const double beyond = std::copysign(std::max(std::abs(e) - opt_.correction_deadband_rad, 0.0), e);
  status_.correction =
      std::clamp(opt_.correction_gain_per_s * beyond, -opt_.max_correction_rad_s, opt_.max_correction_rad_s);
  command(status_.reference.rate + status_.correction);
  last_t_ = r.t;
}

}  // namespace twinspin::motor
