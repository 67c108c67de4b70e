// The simulation scenario of the thesis (MODEL.md §10, eq. (10)).
#include <cmath>
#include <numbers>

#include "sensors/sim/profiles.h"

namespace twinspin::sim {

PaperProfile::PaperProfile(const ProfileOptions& options) : o_(options) {}

MotionState PaperProfile::at(double t) const {
  MotionState m;
  m.euler = o_.initial;
  const double tp = t - o_.still_duration;
  if (tp <= 0.0) return m;

  double angle[3];
  double rate[3];
  for (int i = 0; i < 3; ++i) {
    const double w = 2.0 * std::numbers::pi / o_.paper_periods[i];
    angle[i] = o_.paper_amplitude * std::sin(w * tp);
    rate[i] = o_.paper_amplitude * w * std::cos(w * tp);
  }
  m.euler.heading += angle[0];
  m.euler.pitch += angle[1];
  m.euler.roll += angle[2];
  m.euler_rate = Euler{rate[0], rate[1], rate[2]};

  // V_N = 30 km/h sin(2 pi t' / 100 s) up to t' = 25 s, then 30 km/h; V_E = V_U = 0.
  const RampedSpeed s = ramped_speed(tp, o_.paper_speed, o_.speed_ramp_time);
  m.v_n = Vec3(0.0, s.speed, 0.0);
  m.v_n_dot = Vec3(0.0, s.speed_dot, 0.0);
  return m;
}

std::vector<double> PaperProfile::breakpoints(double t_end) const {
  // The rates jump at the start of the motion; the second derivative of V_N at the end of
  // its ramp (the first derivative is zero on both sides).
  std::vector<double> b;
  for (const double t : {o_.still_duration, o_.still_duration + o_.speed_ramp_time}) {
    if (t > 0.0 && t <= t_end) b.push_back(t);
  }
  return b;
}

}  // namespace twinspin::sim
