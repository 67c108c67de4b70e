#include "daemon/mode_machine.h"

#include <cmath>
#include <numbers>

#include <fmt/format.h>

namespace twinspin::daemon {

void ModeMachine::gnss_fix(std::int64_t now_ns) {
  ++fixes_;
  last_fix_ns_ = now_ns;
}

bool ModeMachine::fixes_fresh(std::int64_t now_ns) const {
  return fixes_ > 0 && static_cast<double>(now_ns - last_fix_ns_) * 1e-9 <= options_.gnss_timeout_s;
}

std::string not_still(const EstimatorView& est, double still_rate, bool require_known) {
  if (est.body_rate > still_rate) {
    return fmt::format("the vehicle is moving ({:.3g} deg/s > {:.3g} deg/s)", est.body_rate / kDeg, still_rate / kDeg);
  }
  if (!est.alignment.still_known) return require_known ? "the stillness is not yet known (its window is not full)" : "";
  if (!est.alignment.still) {
    return fmt::format("the vehicle is moving (stillness test: body rate {:.3g} deg/s RMS)",
                       est.alignment.rate_rms / kDeg);
  }
  return "";
}

namespace {

std::string alignment_state(const AlignmentProgress& a) {
  return fmt::format("waiting for: {}, {:.3g} s of still data",
                     a.waiting_for != AlignmentWait::kReady ? alignment_wait_text(a.waiting_for) : "command",
                     a.elapsed);
}

}  // namespace

CommandResult ModeMachine::handle(const CommandRequest& cmd, const EstimatorView& est, std::int64_t now_ns) {
  CommandResult r;
  auto refuse = [&](std::string why) {
    r.accepted = false;
    r.action = Action::kNone;
    r.reason = std::move(why);
    return r;
  };
  auto accept = [&](std::string what) {
    r.accepted = true;
    r.reason = std::move(what);
    return r;
  };
  if (cmd.name == "mode.alignment") {
    if (cmd.has_heading && !(std::isfinite(cmd.heading) && std::abs(cmd.heading) <= 2.0 * std::numbers::pi))
      return refuse(fmt::format("heading must be a finite angle within +-360 deg, got {} rad", cmd.heading));
    if (est.calibrating) {
      return refuse(fmt::format("an encoder calibration is running ({:.0f} %): alignment waits for its end",
                                100.0 * est.calibration_progress));
    }
    if (const std::string moving = not_still(est, options_.still_rate, false); !moving.empty())
      return refuse(moving + ": alignment needs it still");
    gnss_requested_ = false;
    r.action = Action::kRealign;
    if (cmd.has_heading) r.heading = cmd.heading;
    return accept(cmd.has_heading ? fmt::format("alignment restarted with heading {:.4g} deg", cmd.heading / kDeg)
                                  : std::string("alignment restarted, heading kept"));
  }
  if (cmd.name == "mode.autonomous") {
    if (est.mode == Mode::kAlignment) {
      r.action = Action::kFinishAlignment;
      return accept("alignment finished on command");
    }
    const bool was_gnss = gnss_requested_ || est.mode == Mode::kGnssAided;
    gnss_requested_ = false;
    if (was_gnss) r.action = Action::kEndGnss;
    return accept(was_gnss ? "autonomous (left gnss_aided: fixes no longer used)" : "already autonomous");
  }
  if (cmd.name == "mode.gnss_aided") {
    if (est.mode == Mode::kAlignment)
      return refuse(fmt::format("alignment not finished ({})", alignment_state(est.alignment)));
    if (!fixes_fresh(now_ns)) {
      return refuse(
          fmt::format("no GNSS fix in the last {:.3g} s ({} received so far)", options_.gnss_timeout_s, fixes_));
    }
    if (!gnss_requested_) gnss_aided_seen_ = false;
    gnss_requested_ = true;
    return accept(
        "gnss_aided: the fixes go to the estimator; it is aided (mode gnss_aided) from the second fix that agrees "
        "with the first, and falls back to autonomous when they stop");
  }
  if (cmd.name == "calibrate.encoders") {
    const double duration = cmd.duration_s != 0.0 ? cmd.duration_s : options_.calibration_duration_s;
    const double rate = cmd.table_rate != 0.0 ? cmd.table_rate : options_.calibration_rate;
    if (!(std::isfinite(duration) && duration >= 10.0 && duration <= 7200.0))
      return refuse(fmt::format("duration must be within 10 .. 7200 s, got {} s", duration));
    if (!(std::isfinite(rate) && std::abs(rate) >= 1.0 * kDeg && std::abs(rate) <= 360.0 * kDeg))
      return refuse(
          fmt::format("table rate must be within 1 .. 360 deg/s (either sign), got {:.4g} deg/s", rate / kDeg));
    const double revolutions = duration * std::abs(rate) / (2.0 * std::numbers::pi);
    if (revolutions < options_.min_revolutions) {
      return refuse(fmt::format("{:.4g} s at {:.4g} deg/s is {:.3g} revolutions; the fit needs at least {:.3g}",
                                duration, rate / kDeg, revolutions, options_.min_revolutions));
    }
    if (!est.tables) return refuse("no motor backend (motor.backend: none): the tables cannot be turned");
    if (est.calibrating)
      return refuse(
          fmt::format("an encoder calibration is already running ({:.0f} %)", 100.0 * est.calibration_progress));
    if (est.mode == Mode::kAlignment)
      return refuse(fmt::format("alignment in progress ({}): calibrate after it", alignment_state(est.alignment)));
    if (const std::string moving = not_still(est, options_.still_rate, true); !moving.empty())
      return refuse(moving + ": encoder calibration needs it still");
    r.action = Action::kCalibrateEncoders;
    r.duration_s = duration;
    r.table_rate = rate;
    return accept(
        fmt::format("encoder calibration started: both tables at {:.4g} deg/s for {:.4g} s ({:.3g} "
                    "revolutions) once they reach the rate",
                    rate / kDeg, duration, revolutions));
  }
  if (cmd.name == "calibrate.cancel") {
    if (!est.calibrating) return refuse("no encoder calibration is running");
    r.action = Action::kCancelCalibration;
    return accept(fmt::format("encoder calibration cancelled at {:.0f} %: the old tables stay, modulation resumes",
                              100.0 * est.calibration_progress));
  }
  return refuse(
      fmt::format("unknown command '{}' (known: mode.alignment, mode.autonomous, mode.gnss_aided, calibrate.encoders, "
                  "calibrate.cancel)",
                  cmd.name.substr(0, 64)));
}

Mode ModeMachine::update(Mode estimator_mode, std::int64_t now_ns, bool* left_gnss) {
  if (estimator_mode == Mode::kAlignment) return Mode::kAlignment;
  if (gnss_requested_) {
    if (estimator_mode == Mode::kGnssAided) gnss_aided_seen_ = true;
    const bool fell_back = gnss_aided_seen_ && estimator_mode != Mode::kGnssAided;
    if (fell_back || !fixes_fresh(now_ns)) {
      gnss_requested_ = false;
      if (left_gnss != nullptr) *left_gnss = true;
    }
  }
  return estimator_mode;
}

}  // namespace twinspin::daemon
