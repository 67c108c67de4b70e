#include "daemon/emulated_motion.h"

#include <algorithm>

#include "fusion/truth_model.h"
#include "sensors/sim/kinematics.h"
#include "sensors/sim/quadrature.h"
#include "sensors/sim/rig_simulator.h"

namespace twinspin::daemon {

SimulatedMotion::SimulatedMotion(const sim::SimOptions& options)
    : profile_(sim::make_profile(options.profile, options.seed)),
      lat_(options.lat),
      lon_(options.lon),
      height_(options.height) {
  // The simulator draws the errors (and validates the options) as for a simulated run.
  const sim::RigSimulator rig(options);
  m_a_ = rig.imu_a_errors().forward();
  m_b_ = rig.imu_b_errors().forward();
  eps_a_ = rig.imu_a_errors().gyro_bias0;
  eps_b_ = rig.imu_b_errors().gyro_bias0;
  acc_bias_a_ = rig.imu_a_errors().accel_bias;
  acc_bias_b_ = rig.imu_b_errors().accel_bias;
  delta_ = rig.delta();
  g_a_ = rig.g_sensitivity_a();
  g_b_ = rig.g_sensitivity_b();
}

hw::ImuTruth SimulatedMotion::imu(int imu, double t0, double t1, const hw::TableTrack& table) const {
  const sim::Position p{lat_, lon_, height_};
  hw::ImuTruth out;
  out.gyro.setZero();
  out.acc.setZero();
  out.temp_c = 30.0;
  const double a = std::max(t0, 0.0), b = std::max(t1, a + 1e-9);
  // The table's part of the reading is linear in its rate: its mean over the interval is
  // exactly the angle's change over it (a stepper's table vibrates at tens of Hz, which
  // point rates would alias).
  const double phi_dot = (table.angle(b) - table.angle(a)) / (b - a);
  sim::gauss3_integrate(a, b, 1, [&](double t, double w) {
    const sim::BodyKinematics kin = sim::body_kinematics(profile_->at(t), p);
    const double phi = table.angle(t);
    // MODEL.md §11: J += G f, f the IMU's specific force without its accelerometer bias.
    if (imu == 0) {
      const Vec3 f = accel_a_reading(kin.f_ib_b, phi, Vec3::Zero());
      out.gyro += w * (gyro_a_reading(kin.omega_ib_b, phi, phi_dot, m_a_, eps_a_) + g_a_ * f);
      out.acc += w * (f + acc_bias_a_);
    } else {
      const Vec3 f = accel_b_reading(kin.f_ib_b, phi, delta_, Vec3::Zero());
      out.gyro += w * (gyro_b_reading(kin.omega_ib_b, phi, phi_dot, delta_, m_b_, eps_b_) + g_b_ * f);
      out.acc += w * (f + acc_bias_b_);
    }
  });
  out.gyro /= b - a;
  out.acc /= b - a;
  return out;
}

Euler SimulatedMotion::attitude(double t) const { return profile_->at(std::max(t, 0.0)).euler; }

}  // namespace twinspin::daemon
