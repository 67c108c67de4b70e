#include "sensors/sim/position_track.h"

namespace twinspin::sim {

namespace {

Position plus(const Position& p, const Vec3& d) { return Position{p.lat + d.x(), p.lon + d.y(), p.h + d.z()}; }

}  // namespace

void PositionTrack::advance(double t0, double t1, const Vec3& v0, const Vec3& v_mid, const Vec3& v1) {
  const double dt = t1 - t0;
  p0_ = p1_;
  const Vec3 k1 = position_rate(p0_, v0);
  const Vec3 k2 = position_rate(plus(p0_, 0.5 * dt * k1), v_mid);
  const Vec3 k3 = position_rate(plus(p0_, 0.5 * dt * k2), v_mid);
  const Vec3 k4 = position_rate(plus(p0_, dt * k3), v1);
  p1_ = plus(p0_, dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4));
  r0_ = k1;
  r1_ = position_rate(p1_, v1);
  t0_ = t0;
  t1_ = t1;
  have_interval_ = true;
}

Position PositionTrack::at(double t) const {
  if (!have_interval_) return p1_;
  const double dt = t1_ - t0_;
  const double s = (t - t0_) / dt;
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
  const double h10 = s3 - 2.0 * s2 + s;
  const double h01 = -2.0 * s3 + 3.0 * s2;
  const double h11 = s3 - s2;
  const Vec3 a(p0_.lat, p0_.lon, p0_.h), b(p1_.lat, p1_.lon, p1_.h);
  const Vec3 x = h00 * a + h10 * dt * r0_ + h01 * b + h11 * dt * r1_;
  return Position{x.x(), x.y(), x.z()};
}

}  // namespace twinspin::sim
