// The concrete motion profiles (see ProfileOptions in motion_profile.h for the laws).
#pragma once

#include <array>
#include <cstdint>

#include "sensors/sim/motion_profile.h"

namespace twinspin::sim {

/// Ground speed s(t') = speed sin(pi t' / (2 ramp)) for 0 <= t' < ramp, then speed; 0 before.
/// Returns {s, ds/dt}.
struct RampedSpeed {
  double speed = 0.0;      // m/s
  double speed_dot = 0.0;  // m/s^2
};
[[nodiscard]] RampedSpeed ramped_speed(double t_prime, double speed, double ramp);

/// Level velocity of magnitude s along heading psi, and its derivative for heading rate
/// psi_dot: v = s [sin psi, cos psi, 0].
void velocity_along_heading(const RampedSpeed& s, double psi, double psi_dot, Vec3& v_n, Vec3& v_n_dot);

/// The breakpoints every moving profile has in (0, t_end]: the end of the still period and,
/// with a ramped speed, the end of the ramp.
[[nodiscard]] std::vector<double> start_breakpoints(const ProfileOptions& o, double t_end);

class StillProfile final : public MotionProfile {
 public:
  explicit StillProfile(const ProfileOptions& options);
  [[nodiscard]] MotionState at(double t) const override;
  [[nodiscard]] std::string_view name() const override { return "still"; }
  [[nodiscard]] std::vector<double> breakpoints(double t_end) const override;

 private:
  Euler initial_;
  double accel_, accel_start_, accel_duration_;  // the push of ProfileOptions::still_accel
};

class PaperProfile final : public MotionProfile {
 public:
  explicit PaperProfile(const ProfileOptions& options);
  [[nodiscard]] MotionState at(double t) const override;
  [[nodiscard]] std::string_view name() const override { return "paper"; }
  [[nodiscard]] std::vector<double> breakpoints(double t_end) const override;

 private:
  ProfileOptions o_;
};

class TurnsProfile final : public MotionProfile {
 public:
  explicit TurnsProfile(const ProfileOptions& options);
  [[nodiscard]] MotionState at(double t) const override;
  [[nodiscard]] std::string_view name() const override { return "turns"; }
  [[nodiscard]] std::vector<double> breakpoints(double t_end) const override;

 private:
  ProfileOptions o_;
};

class RandomProfile final : public MotionProfile {
 public:
  RandomProfile(const ProfileOptions& options, std::uint64_t seed);
  [[nodiscard]] MotionState at(double t) const override;
  [[nodiscard]] std::string_view name() const override { return "random"; }
  [[nodiscard]] std::vector<double> breakpoints(double t_end) const override;

  struct Component {
    double amplitude = 0.0;  // rad
    double omega = 0.0;      // rad/s
    double phase = 0.0;      // rad
  };
  /// The drawn components of heading (0), pitch (1), roll (2).
  [[nodiscard]] const std::array<std::vector<Component>, 3>& components() const { return components_; }

 private:
  ProfileOptions o_;
  std::array<std::vector<Component>, 3> components_;
};

}  // namespace twinspin::sim
