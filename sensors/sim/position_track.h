// Position (lat, lon, h) integrated from the profile's velocity, one sample interval at a
// time (classical RK4), with a cubic Hermite dense output inside the interval for the
// quadrature nodes. Position only enters the rates through Earth and transport rate and
// gravity, so its accuracy needs are mild; RK4 at 1-10 ms steps is accurate to far below
// a millimetre per hour at vehicle speeds.
#pragma once

#include "sensors/sim/kinematics.h"

namespace twinspin::sim {

class PositionTrack {
 public:
  explicit PositionTrack(const Position& start) : p1_(start) {}

  /// Advance from the current end time t0 to t1 with the velocities at t0, (t0+t1)/2, t1
  /// (m/s ENU). The previous end becomes the start of the new interval.
  void advance(double t0, double t1, const Vec3& v0, const Vec3& v_mid, const Vec3& v1);

  /// Position at t within the last interval [t0, t1] (cubic Hermite on the end values and
  /// rates); before the first advance(), the start position.
  [[nodiscard]] Position at(double t) const;

  /// Position at the end of the last interval.
  [[nodiscard]] const Position& end() const { return p1_; }

 private:
  double t0_ = 0.0, t1_ = 0.0;
  Position p0_, p1_;
  Vec3 r0_ = Vec3::Zero(), r1_ = Vec3::Zero();  // d(lat, lon, h)/dt at t0, t1
  bool have_interval_ = false;
};

}  // namespace twinspin::sim
