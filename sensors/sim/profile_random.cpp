// Smooth random motion: per Euler angle a sum of a few sinusoids with random amplitudes,
// periods and phases drawn from the seed (NoiseSource::kProfile), after the still period.
#include <cmath>
#include <numbers>

#include "sensors/sim/normal_stream.h"
#include "sensors/sim/profiles.h"

namespace twinspin::sim {

RandomProfile::RandomProfile(const ProfileOptions& options, std::uint64_t seed) : o_(options) {
  NormalStream rng(seed, NoiseSource::kProfile);
  const double log_min = std::log(o_.random_period_min);
  const double log_max = std::log(o_.random_period_max);
  for (int axis = 0; axis < 3; ++axis) {
    const double a_max = o_.random_max_amplitude[axis] / (2.0 * o_.random_components);
    for (int i = 0; i < o_.random_components; ++i) {
      Component c;
      c.amplitude = a_max * (0.5 + 0.5 * rng.uniform());
      c.omega = 2.0 * std::numbers::pi / std::exp(log_min + (log_max - log_min) * rng.uniform());
      c.phase = 2.0 * std::numbers::pi * rng.uniform();
      components_[static_cast<std::size_t>(axis)].push_back(c);
    }
  }
}

MotionState RandomProfile::at(double t) const {
  MotionState m;
  m.euler = o_.initial;
  const double tp = t - o_.still_duration;
  if (tp <= 0.0) return m;

  double angle[3] = {0.0, 0.0, 0.0};
  double rate[3] = {0.0, 0.0, 0.0};
  for (std::size_t axis = 0; axis < 3; ++axis) {
    for (const Component& c : components_[axis]) {
      // - sin(phase) makes every angle start from its initial value (continuous attitude).
      angle[axis] += c.amplitude * (std::sin(c.omega * tp + c.phase) - std::sin(c.phase));
      rate[axis] += c.amplitude * c.omega * std::cos(c.omega * tp + c.phase);
    }
  }
  m.euler.heading += angle[0];
  m.euler.pitch += angle[1];
  m.euler.roll += angle[2];
  m.euler_rate = Euler{rate[0], rate[1], rate[2]};
  velocity_along_heading(ramped_speed(tp, o_.moving_speed, o_.speed_ramp_time), m.euler.heading, m.euler_rate.heading,
                         m.v_n, m.v_n_dot);
  return m;
}

std::vector<double> RandomProfile::breakpoints(double t_end) const {
  std::vector<double> b = start_breakpoints(o_, t_end);
  return b;
}

}  // namespace twinspin::sim
