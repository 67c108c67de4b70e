#include "daemon/bus/ros_imu.h"

namespace twinspin::bus {
namespace {

void set(geometry_msgs_msg_dds__Vector3_& out, const Vec3& v) {
  out.x = v.x();
  out.y = v.y();
  out.z = v.z();
}

/// A diagonal 3x3 covariance, row-major.
void diagonal(double (&out)[9], double xx, double yy, double zz) {  // NOLINT(*-avoid-c-arrays): the C type's
  for (double& e : out) e = 0.0;
  out[0] = xx;
  out[4] = yy;
  out[8] = zz;
}

}  // namespace

Mat3 C_flu_b() {
  Mat3 C;
  C << 0.0, -1.0, 0.0,  //
      1.0, 0.0, 0.0,    //
      0.0, 0.0, 1.0;
  return C;
}

Quat q_flu_enu(const Quat& q_b_n) {
  // C_flu_n = C_b_n C_flu_b (MODEL.md §2: C_a_b maps a coordinates to b)
  return (q_b_n * Quat(C_flu_b())).normalized();
}

std_msgs_msg_dds__Header_ ros_header(std::int64_t unix_ns, const std::string& frame_id) {
  std_msgs_msg_dds__Header_ h{};
  const std::int64_t sec = unix_ns >= 0 ? unix_ns / 1'000'000'000 : (unix_ns - 999'999'999) / 1'000'000'000;
  h.stamp.sec = static_cast<std::int32_t>(sec);
  h.stamp.nanosec = static_cast<std::uint32_t>(unix_ns - sec * 1'000'000'000);
  // The C type has a char*; dds_write only reads it.
  h.frame_id = const_cast<char*>(frame_id.c_str());  // NOLINT(cppcoreguidelines-pro-type-const-cast)
  return h;
}

sensor_msgs_msg_dds__Imu_ to_ros_imu(const ImuOutput& m, std::int64_t unix_ns, const std::string& frame_id) {
  sensor_msgs_msg_dds__Imu_ r{};
  r.header = ros_header(unix_ns, frame_id);
  const Quat q = q_flu_enu(m.q_b_n);
  r.orientation.x = q.x();
  r.orientation.y = q.y();
  r.orientation.z = q.z();
  r.orientation.w = q.w();
  // Roll turns about the longitudinal axis (x_flu), pitch about the lateral one (y_flu),
  // heading about the vertical (z_flu); to first order the errors are those turns.
  const Euler& s = m.sigma_euler;
  diagonal(r.orientation_covariance, s.roll * s.roll, s.pitch * s.pitch, s.heading * s.heading);
  const Mat3 C_b_flu = C_flu_b().transpose();
  set(r.angular_velocity, C_b_flu * m.omega_ib_b);
  const double vw = m.sigma_omega * m.sigma_omega;
  diagonal(r.angular_velocity_covariance, vw, vw, vw);
  set(r.linear_acceleration, C_b_flu * m.f_ib_b);
  const double vf = m.sigma_f * m.sigma_f;
  diagonal(r.linear_acceleration_covariance, vf, vf, vf);
  return r;
}

}  // namespace twinspin::bus
