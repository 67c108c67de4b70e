// A turntable on a stepper, for tests and for the simulator backend: it takes step
// commands like the real generator and turns with inertia. The stepper's torque follows
// the lead of the commanded over the rotor angle, T = T_hold · sin(2π e / (4 full
// steps)) (a two-phase hybrid stepper's static torque curve); when the load or the
// acceleration asks for more, the rotor falls back by whole electrical cycles (4 full
// steps) — missed steps, which the encoder sees and the step count does not.
#pragma once

#include <cstdint>

#include "motor/step_generator.h"

namespace twinspin::motor {

struct SimulatedTableOptions {
  int full_steps_per_rev = 200;  // 1.8° motor
  int microsteps = 16;
  double gear_ratio = 1.0;      // motor turns per table turn
  double inertia_kg_m2 = 2e-4;  // table + payload, at the motor
  double holding_torque_n_m = 0.4;
  double friction_n_m = 0.005;  // Coulomb
  double damping_n_m_s = 0.01;  // viscous (with the driver's own damping)
  double max_rate_steps_s = 20000;
  double dt_s = 2e-5;            // integration step
  double start_angle_rad = 0.0;  // table angle at t = 0
};

class SimulatedTable final : public StepGenerator {
 public:
  explicit SimulatedTable(SimulatedTableOptions options = {}, double t0 = 0.0);

  void enable(bool on) override { enabled_ = on; }
  void set_rate(double steps_per_s) override;
  [[nodiscard]] std::int64_t position() const override { return position_; }
  [[nodiscard]] bool enabled() const override { return enabled_; }
  [[nodiscard]] double rate() const override { return rate_; }

  /// Runs the steps and the dynamics up to time t (s).
  void advance_to(double t);
  [[nodiscard]] double time() const { return t_; }
  /// True table angle, rad, and rate, rad/s.
  [[nodiscard]] double angle() const { return theta_ / opt_.gear_ratio; }
  [[nodiscard]] double angular_rate() const { return omega_ / opt_.gear_ratio; }
  /// Table angle per step, rad.
  [[nodiscard]] double step_angle() const;
  /// Microsteps lost so far (commanded minus where the rotor settled, whole cycles).
  [[nodiscard]] std::int64_t missed_steps() const;
  /// Blocks the table (a collision, a seized bearing): it stops and stays.
  void set_jammed(bool jammed) { jammed_ = jammed; }
  void set_load_torque(double n_m) { load_n_m_ = n_m; }

 private:
  SimulatedTableOptions opt_;
  double t_;
  double theta_;  // motor shaft angle, rad
  double omega_ = 0.0;
  double theta_start_;
  double rate_ = 0.0;
  double step_phase_ = 0.0;  // fractional step accumulated
  std::int64_t position_ = 0;
  bool enabled_ = false;
  bool jammed_ = false;
  double load_n_m_ = 0.0;
};

}  // namespace twinspin::motor
