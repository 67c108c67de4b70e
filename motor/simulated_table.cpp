#include "motor/simulated_table.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace twinspin::motor {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
}

SimulatedTable::SimulatedTable(SimulatedTableOptions options, double t0)
    : opt_(options), t_(t0), theta_(options.start_angle_rad * options.gear_ratio), theta_start_(theta_) {}

double SimulatedTable::step_angle() const {
  return kTwoPi / (opt_.full_steps_per_rev * opt_.microsteps * opt_.gear_ratio);
}

void SimulatedTable::set_rate(double steps_per_s) { rate_ = sanitized_rate(steps_per_s, opt_.max_rate_steps_s); }

std::int64_t SimulatedTable::missed_steps() const {
  const double motor_step = kTwoPi / (opt_.full_steps_per_rev * opt_.microsteps);
  const double commanded = theta_start_ + static_cast<double>(position_) * motor_step;
  const double cycle = 4.0 * kTwoPi / opt_.full_steps_per_rev;  // one electrical cycle: 4 full steps
  const double lost_cycles = std::round((commanded - theta_) / cycle);
  return static_cast<std::int64_t>(lost_cycles) * 4 * opt_.microsteps;
}

void SimulatedTable::advance_to(double t) {
  const double motor_step = kTwoPi / (opt_.full_steps_per_rev * opt_.microsteps);
  const double electrical = opt_.full_steps_per_rev / 4.0;  // electrical cycles per motor turn
  while (t_ < t) {
    const double dt = std::min(opt_.dt_s, t - t_);
    if (enabled_) {
      step_phase_ += rate_ * dt;
      while (step_phase_ >= 1.0) {
        ++position_;
        step_phase_ -= 1.0;
      }
      while (step_phase_ <= -1.0) {
        --position_;
        step_phase_ += 1.0;
      }
    }
    if (jammed_) {
      omega_ = 0.0;
    } else {
      const double commanded = theta_start_ + static_cast<double>(position_) * motor_step;
      const double motor = enabled_ ? opt_.holding_torque_n_m * std::sin(electrical * (commanded - theta_)) : 0.0;
      double torque = motor - opt_.damping_n_m_s * omega_;
      const double resist = opt_.friction_n_m + load_n_m_;
      if (omega_ != 0.0) {
        torque -= std::copysign(resist, omega_);
      } else if (std::abs(torque) <= resist) {
        torque = 0.0;  // static friction holds
      } else {
        torque -= std::copysign(resist, torque);
      }
      const double omega_new = omega_ + torque / opt_.inertia_kg_m2 * dt;
      // Coulomb friction stops the rotor rather than reversing it.
      omega_ = (omega_ != 0.0 && omega_new * omega_ < 0.0 && std::abs(motor) <= resist) ? 0.0 : omega_new;
      theta_ += omega_ * dt;  // semi-implicit Euler
    }
    t_ += dt;
  }
}

}  // namespace twinspin::motor
