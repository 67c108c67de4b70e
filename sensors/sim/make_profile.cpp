#include <cmath>
#include <stdexcept>
#include <string>

#include "sensors/sim/profiles.h"

namespace twinspin::sim {

std::string_view to_string(ProfileKind kind) {
  switch (kind) {
    case ProfileKind::kPaper: return "paper";
    case ProfileKind::kStill: return "still";
    case ProfileKind::kTurns: return "turns";
    case ProfileKind::kRandom: return "random";
  }
  return "?";
}

std::optional<ProfileKind> profile_kind_from_string(std::string_view name) {
  for (const ProfileKind k : {ProfileKind::kPaper, ProfileKind::kStill, ProfileKind::kTurns, ProfileKind::kRandom}) {
    if (name == to_string(k)) return k;
  }
  return std::nullopt;
}

namespace {

[[noreturn]] void fail(const char* field, const std::string& what) {
  throw std::invalid_argument(std::string("profile.") + field + ": " + what);
}

void require_finite(const char* field, double v) {
  if (!std::isfinite(v)) fail(field, "must be finite");
}

void require_positive(const char* field, double v) {
  if (!std::isfinite(v) || v <= 0.0) fail(field, "must be a finite number > 0, got " + std::to_string(v));
}

}  // namespace

void validate(const ProfileOptions& o) {
  if (!std::isfinite(o.still_duration) || o.still_duration < 0.0) {
    fail("still_duration", "must be >= 0 s, got " + std::to_string(o.still_duration));
  }
  require_finite("initial.heading", o.initial.heading);
  require_finite("initial.pitch", o.initial.pitch);
  require_finite("initial.roll", o.initial.roll);
  if (std::abs(o.initial.pitch) >= 1.5) fail("initial.pitch", "must be within +-1.5 rad (away from +-90 deg)");
  require_finite("paper_amplitude", o.paper_amplitude);
  for (int i = 0; i < 3; ++i) require_positive("paper_periods", o.paper_periods[i]);
  require_finite("paper_speed", o.paper_speed);
  require_positive("speed_ramp_time", o.speed_ramp_time);
  require_finite("turn_rate", o.turn_rate);
  require_positive("turn_duration", o.turn_duration);
  if (!std::isfinite(o.turn_pause) || o.turn_pause < 0.0) fail("turn_pause", "must be >= 0 s");
  if (o.random_components < 1 || o.random_components > 32) fail("random_components", "must be in [1, 32]");
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(o.random_max_amplitude[i]) || o.random_max_amplitude[i] < 0.0) {
      fail("random_max_amplitude", "must be >= 0 rad");
    }
  }
  if (std::abs(o.initial.pitch) + o.random_max_amplitude[1] >= 1.5 && o.kind == ProfileKind::kRandom) {
    fail("random_max_amplitude", "pitch could come within 0.07 rad of +-90 deg");
  }
  if (o.kind == ProfileKind::kPaper && std::abs(o.initial.pitch) + std::abs(o.paper_amplitude) >= 1.5) {
    fail("paper_amplitude", "pitch could come within 0.07 rad of +-90 deg");
  }
  require_positive("random_period_min", o.random_period_min);
  require_positive("random_period_max", o.random_period_max);
  if (o.random_period_max < o.random_period_min) fail("random_period_max", "must be >= random_period_min");
  require_finite("moving_speed", o.moving_speed);
  require_finite("still_accel", o.still_accel);
  if (std::abs(o.still_accel) > 100.0) fail("still_accel", "must be within +-100 m/s^2");
  if (!std::isfinite(o.still_accel_start) || o.still_accel_start < 0.0) fail("still_accel_start", "must be >= 0 s");
  if (!std::isfinite(o.still_accel_duration) || o.still_accel_duration < 0.0) {
    fail("still_accel_duration", "must be >= 0 s");
  }
}

std::unique_ptr<MotionProfile> make_profile(const ProfileOptions& options, std::uint64_t seed) {
  validate(options);
  switch (options.kind) {
    case ProfileKind::kPaper: return std::make_unique<PaperProfile>(options);
    case ProfileKind::kStill: return std::make_unique<StillProfile>(options);
    case ProfileKind::kTurns: return std::make_unique<TurnsProfile>(options);
    case ProfileKind::kRandom: return std::make_unique<RandomProfile>(options, seed);
  }
  throw std::invalid_argument("profile.kind: unknown profile");
}

}  // namespace twinspin::sim
