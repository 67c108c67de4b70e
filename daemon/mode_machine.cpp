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

CommandResult ModeMachine::handle(const CommandRequest& cmd, const EstimatorView& est, std::int64_t now_ns) {
  CommandResult r;
  auto refuse = [&](std::string why) {
    r.accepted = false;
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
    if (est.body_rate > options_.still_rate) {
      return refuse(fmt::format("the vehicle is moving ({:.3g} deg/s > {:.3g} deg/s): alignment needs it still",
                                est.body_rate / kDeg, options_.still_rate / kDeg));
    }
    gnss_requested_ = false;
    r.restart_alignment = true;
    r.heading = cmd.has_heading ? cmd.heading : options_.default_heading;
    return accept(fmt::format("alignment restarted with heading {:.4g} deg", r.heading / kDeg));
  }
  if (cmd.name == "mode.autonomous") {
    if (est.mode == Mode::kAlignment)
      return refuse(fmt::format("alignment not finished ({:.3g} s of levelling to go)", est.level_remaining_s));
    const bool was_gnss = gnss_requested_;
    gnss_requested_ = false;
    return accept(was_gnss ? "autonomous (left gnss_aided)" : "already autonomous");
  }
  if (cmd.name == "mode.gnss_aided") {
    if (est.mode == Mode::kAlignment)
      return refuse(fmt::format("alignment not finished ({:.3g} s of levelling to go)", est.level_remaining_s));
    if (!fixes_fresh(now_ns)) {
      return refuse(
          fmt::format("no GNSS fix in the last {:.3g} s ({} received so far)", options_.gnss_timeout_s, fixes_));
    }
    gnss_requested_ = true;
    return accept(
        "gnss_aided: fixes arrive and are counted; fusing them is a later issue, the attitude is the autonomous one");
  }
  return refuse(fmt::format("unknown command '{}' (known: mode.alignment, mode.autonomous, mode.gnss_aided)",
                            cmd.name.substr(0, 64)));
}

Mode ModeMachine::update(Mode estimator_mode, std::int64_t now_ns, bool* left_gnss) {
  if (estimator_mode == Mode::kAlignment) return Mode::kAlignment;
  if (gnss_requested_ && !fixes_fresh(now_ns)) {
    gnss_requested_ = false;
    if (left_gnss != nullptr) *left_gnss = true;
  }
  return gnss_requested_ ? Mode::kGnssAided : Mode::kAutonomous;
}

}  // namespace twinspin::daemon
