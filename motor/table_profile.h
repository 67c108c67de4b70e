// The table's reference motion: the modulation law of MODEL.md §1 (modulation_law.h)
// followed within a rate and an acceleration limit. The reference starts where the table
// is and converges to the law with the time constant 1/gain, so a start, a change of law
// or a law beyond the limits gives a smooth, limited motion instead of a jump. The filter
// uses the measured angles (MODEL.md §5): following the law exactly matters less than
// moving smoothly.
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
  /// Adds `offset` (rad) to the law's angle: a law that continues from where another left
  /// the table (offset = that angle - law.angle(0)) instead of from the law's own zero.
  void set_offset(double offset) { offset_ = offset; }
  /// Advances to t (> the last call) and returns the reference.
  Reference update(double t);

  [[nodiscard]] const ModulationLaw& law() const { return law_; }
  [[nodiscard]] const ProfileLimits& limits() const { return lim_; }
  /// The law's angle at t, rad (the target the reference converges to).
  [[nodiscard]] double law_angle(double t) const { return offset_ + law_.angle(t - t0_); }

 private:
  ModulationLaw law_;
  ProfileLimits lim_;
  double t0_ = 0.0;
  double offset_ = 0.0;  // rad
  double t_ = 0.0;
  Reference ref_;
};

}  // namespace twinspin::motor
