// Body motion profiles for the rig simulator: attitude and velocity as analytic functions
// of time, with exact time derivatives (the body rate is computed from the Euler rates,
// never by differencing).
#pragma once

#include <cstdint>
#include <memory>
#include <numbers>
#include <optional>
#include <string_view>
#include <vector>

#include "fusion/frames.h"

namespace twinspin::sim {

/// The body motion at one instant. Units: rad, rad/s, m/s (ENU), m/s^2.
struct MotionState {
  Euler euler;                  // heading, pitch, roll (MODEL.md §2), rad
  Euler euler_rate;             // their time derivatives, rad/s
  Vec3 v_n = Vec3::Zero();      // velocity against the Earth, ENU, m/s
  Vec3 v_n_dot = Vec3::Zero();  // d v_n / dt (in n, not the ground-speed change), m/s^2
};

class MotionProfile {
 public:
  virtual ~MotionProfile() = default;
  /// The motion at time t, s (t >= 0).
  [[nodiscard]] virtual MotionState at(double t) const = 0;
  /// The profile's name as in the CLI (paper, still, turns, random).
  [[nodiscard]] virtual std::string_view name() const = 0;
  /// Times in (0, t_end], ascending, where the motion (angles, rates, velocity or its
  /// derivative) is not smooth. The simulator splits its quadrature there, so a rate step
  /// inside a sample interval is still integrated exactly.
  [[nodiscard]] virtual std::vector<double> breakpoints(double t_end) const = 0;
};

enum class ProfileKind { kPaper, kStill, kTurns, kRandom };

[[nodiscard]] std::string_view to_string(ProfileKind kind);
/// "paper", "still", "turns", "random"; nullopt for anything else.
[[nodiscard]] std::optional<ProfileKind> profile_kind_from_string(std::string_view name);

/// Parameters of all profiles (SI units: s, rad, rad/s, m/s). Every profile starts with
/// `still_duration` seconds at rest at the attitude `initial`; the `still` profile stays
/// there for the whole run. Time after the still period is t' = t - still_duration.
struct ProfileOptions {
  ProfileKind kind = ProfileKind::kPaper;
  double still_duration = 600.0;  // s
  Euler initial;                  // rad; added to the angle laws below (paper: initial heading)

  // paper (MODEL.md §10, eq. (10)): angle_i = paper_amplitude sin(2 pi t' / paper_periods_i),
  // V_N = paper_speed sin(pi t' / (2 speed_ramp_time)) for t' < speed_ramp_time, then
  // paper_speed; V_E = 0, height constant.
  double paper_amplitude = 15.0 * std::numbers::pi / 180.0;  // rad
  Vec3 paper_periods = Vec3(14.0, 13.0, 12.0);               // s: heading, pitch, roll
  double paper_speed = 30.0 / 3.6;                           // m/s, northwards
  double speed_ramp_time = 25.0;                             // s (quarter period of the 100 s sine)

  // turns: heading rate +turn_rate for turn_duration, still for turn_pause, -turn_rate for
  // turn_duration, still for turn_pause, and so on (the heading swings back and forth).
  double turn_rate = 10.0 * std::numbers::pi / 180.0;  // rad/s
  double turn_duration = 18.0;                         // s (180 deg at the default rate)
  double turn_pause = 0.0;                             // s

  // random: per angle a sum of random_components sinusoids A (sin(w t' + p) - sin p), with
  // A uniform in [0.5, 1] * random_max_amplitude / (2 random_components) (so the angle stays
  // within +-random_max_amplitude), the period log-uniform in [random_period_min,
  // random_period_max] and the phase uniform; drawn from the run's seed.
  int random_components = 3;
  Vec3 random_max_amplitude = Vec3(90.0, 20.0, 20.0) * (std::numbers::pi / 180.0);  // rad: heading, pitch, roll
  double random_period_min = 5.0;                                                   // s
  double random_period_max = 60.0;                                                  // s

  // still: a level acceleration along the heading of still_accel (m/s^2) for
  // still_accel_duration (s) from still_accel_start (s, absolute time); the velocity then
  // stays (the attitude never changes). 0 = none.
  double still_accel = 0.0;
  double still_accel_start = 0.0;
  double still_accel_duration = 0.0;

  // turns and random: ground speed along the heading (level), ramped in like paper_speed
  // over speed_ramp_time. 0 keeps the base at rest (rotations only).
  double moving_speed = 0.0;  // m/s
};

/// Throws std::invalid_argument naming the field ("profile.<field>") if an option is out
/// of range.
void validate(const ProfileOptions& options);

/// The profile of options.kind; `seed` drives the random profile only.
[[nodiscard]] std::unique_ptr<MotionProfile> make_profile(const ProfileOptions& options, std::uint64_t seed);

}  // namespace twinspin::sim
