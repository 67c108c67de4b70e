// The table's reference motion: the modulation law of MODEL.md §1 (modulation_law.h)
// followed within a rate and an acceleration limit. The reference starts where the table
// is and converges to the law with the time constant 1/gain, so a start, a change of law
// or a law beyond the limits gives a smooth, limited motion instead of a jump. The filter
// uses the measured angles (MODEL.md §5): following the law exactly matters less than
// moving smoothly.
//
// A change of law (change_law) first brings the rate onto the new law's rate at the
// acceleration limit, and only then takes the law's angle from where the reference is:
// it never chases the angle the ramp lost. Chasing it (a reset onto the new law) overshoots
// the new rate for a second or more, by up to the rate limit, depending on where the old
// law was when it changed: a calibration run's constant rate would not be constant.
#pragma once

#include "motor/modulation_law.h"

namespace twinspin::motor {

struct ProfileLimits {
  double max_rate_rad_s = 1.0;
  double max_accel_rad_s2 = 1.0;
  double gain_per_s = 2.0;  // convergence of the reference onto the law
};

struct Reference {
  double angle = 0.0;  // rad
  double rate = 0.0;   // rad/s
  double accel = 0.0;  // rad/s^2
};

class TableProfile {
 public:
  TableProfile(ModulationLaw law, ProfileLimits limits);

  /// Starts the reference at time t from the table's angle and rate; the law's own time
  /// starts at t too (its phase is then law.phase).
  void reset(double t, double angle, double rate);
  /// A change of law at time t (the law's own time starts at t) from the reference's
  /// angle and rate: the rate ramps onto the law's rate within the limits, then the law's
  /// angle is offset to continue from the angle reached (no catching up).
  void change_law(double t, double angle, double rate);
  /// Advances to t (> the last call) and returns the reference.
  Reference update(double t);

  [[nodiscard]] const ModulationLaw& law() const { return law_; }
  [[nodiscard]] const ProfileLimits& limits() const { return lim_; }
  /// The law's angle at t, rad (the target the reference converges to).
  [[nodiscard]] double law_angle(double t) const { return offset_ + law_.angle(t - t0_); }

 private:
  /// One step of dt towards the rate `wanted` within the acceleration limit; true when
  /// the rate reached it.
  bool advance(double wanted, double dt);

  ModulationLaw law_;
  ProfileLimits lim_;
  double t0_ = 0.0;
  double offset_ = 0.0;         // rad, added to the law's angle (a law continued from another)
  bool matching_rate_ = false;  // a change of law still ramps the rate onto the law's
  double t_ = 0.0;
  Reference ref_;
};

}  // namespace twinspin::motor
