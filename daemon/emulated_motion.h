// What the emulated rig's IMUs feel: the rig simulator's body motion (sensors/sim, the
// sim: section's scenario) and its IMU errors (Table 1, sim.errors; the gyros'
// g-sensitivity G_A, G_B of sim.gyro_g_sensitivity_dpsg, MODEL.md §11), with the emulated
// tables' true angles (and their mean rates over each sample) in place of the law's — eq. (1) of MODEL.md through
// fusion/truth_model.h. IMU B's time offset and the table ripple are the simulator's only
// (the config refuses them here). The MPU6050 emulator adds its quantisation; the random parts of
// the simulator's errors (white noise, the bias walk) are left out. The base stays at its
// start position (the transport rate of a moving vehicle, < 1 deg/h at 30 km/h, is left out).
#pragma once

#include <memory>

#include "sensors/hw/emulated_hw.h"
#include "sensors/sim/motion_profile.h"
#include "sensors/sim/sim_options.h"

namespace twinspin::daemon {

class SimulatedMotion final : public hw::EmulatedMotion {
 public:
  explicit SimulatedMotion(const sim::SimOptions& options);
  [[nodiscard]] hw::ImuTruth imu(int imu, double t0, double t1, const hw::TableTrack& table) const override;
  /// The body's true attitude at run time t (for tests and logs).
  [[nodiscard]] Euler attitude(double t) const;

 private:
  std::unique_ptr<sim::MotionProfile> profile_;
  double lat_, lon_, height_;
  Mat3 m_a_ = Mat3::Identity(), m_b_ = Mat3::Identity();
  Vec3 eps_a_ = Vec3::Zero(), eps_b_ = Vec3::Zero();
  Vec3 acc_bias_a_ = Vec3::Zero(), acc_bias_b_ = Vec3::Zero();
  Mat3 g_a_ = Mat3::Zero(), g_b_ = Mat3::Zero();  // rad/s per m/s^2 (zero when not simulated)
  double delta_ = 0.0;
};

}  // namespace twinspin::daemon
