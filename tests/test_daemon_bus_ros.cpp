// The ROS 2 Imu of twinspind (on by default): a plain Cyclone reader of the type written
// from the ROS 2 message definitions (idl/ros/sensor_msgs/msg/Imu.idl; the DDS topic
// rt/<prefix>imu, type sensor_msgs::msg::dds_::Imu_, as a ROS 2 node with rmw_cyclonedds
// subscribes) receives it over UDP; each message matches the daemon's own Attitude of the
// same sample converted to ROS's frames (REP 103: ENU, body FLU), its covariances are the
// filter's sigma squared and non-negative, and the specific force of a level vehicle points
// up (z of FLU); the serialized bytes are XCDR1 little endian in the ROS 2 layout. The
// simulator turns (heading swings) at 2x real time.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <gtest/gtest.h>

#include "daemon/backends.h"
#include "daemon/bus/domains.h"
#include "daemon/config.h"
#include "diagnostic_msgs/msg/DiagnosticArray.h"  // idl/ros/, not idl/twinspin.idl
#include "fusion/units.h"
#include "sensor_msgs/msg/Imu.h"
#include "tests/support/daemon_runner.h"

using namespace twinspin;
using twinspin::testing::eventually;

namespace {

/// The test's own statement of the conversion (docs/ros.md): the FLU axes in b (RFU)
/// coordinates are forward = y_b, left = -x_b, up = z_b.
Mat3 flu_axes_in_b() {
  Mat3 C;
  C.col(0) = Vec3(0, 1, 0);   // x_flu
  C.col(1) = Vec3(-1, 0, 0);  // y_flu
  C.col(2) = Vec3(0, 0, 1);   // z_flu
  return C;
}

constexpr std::int64_t kStampTolerance_ns = 50'000;  // the two processes' clock offsets agree to this

}  // namespace

class DaemonRos : public twinspin::testing::DaemonTest {};

TEST_F(DaemonRos, ImuReachesAPlainReaderAndMatchesTheAttitudeInRosFrames) {
  ASSERT_FALSE(bus::roudi_running()) << "a RouDi runs on this machine: this test needs none";
  // GIVEN the turns scenario (heading swings at 10 deg/s after 12 s still) at 2x real
  // time, heading 30 deg, the config's ros: section as shipped (on, 100 Hz, imu_link)
  const std::string config = write_config({{"sim.time_scale", "2"},
                                           {"sim.duration_s", "100000"},
                                           {"sim.scenario", "turns"},
                                           {"sim.still_s", "12"},
                                           {"sim.heading_deg", "30"},
                                           {"estimator.site.heading_deg", "30"},
                                           {"publish.samples", "false"},
                                           {"sim.gnss_rate_hz", "0"},
                                           {"publish.start_after_readers", "1"}});
  const daemon::DaemonConfig c = daemon::load_daemon_config(config);
  ASSERT_TRUE(c.publish.ros.enabled);
  ASSERT_EQ(c.publish.ros.imu_hz, 100.0);
  ASSERT_NEAR(c.sim.options.profile.initial.heading, 30.0 * kDeg, 1e-12);

  // The Attitude of the daemon (bus types) and, on the same participant, the plain reader
  // of the ROS type on the ROS name
  bus::DataDomain data(c.dds, false);
  bus::Reader<twinspin_bus_Attitude> attitude(data.participant(), data.attitude, bus::kStreamRecordQos);
  const std::string ros_topic = "rt/" + prefix_ + "imu";
  const dds_entity_t topic =
      dds_create_topic(data.participant().get(), &sensor_msgs_msg_dds__Imu__desc, ros_topic.c_str(), nullptr, nullptr);
  ASSERT_GT(topic, 0) << dds_strretcode(topic);
  EXPECT_STREQ(sensor_msgs_msg_dds__Imu__desc.m_typename, "sensor_msgs::msg::dds_::Imu_");
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 256);
  const dds_entity_t reader = dds_create_reader(data.participant().get(), topic, qos, nullptr);
  dds_delete_qos(qos);
  ASSERT_GT(reader, 0) << dds_strretcode(reader);
  // ... and one that takes the serialized bytes, as they cross the network
  const dds_entity_t raw = dds_create_reader(data.participant().get(), topic, nullptr, nullptr);
  ASSERT_GT(raw, 0) << dds_strretcode(raw);

  // WHEN the daemon runs
  start_daemon(config);
  ASSERT_TRUE(daemon_ready(60.0)) << daemon_log();
  // THEN its log names the ROS topic, over UDP
  EXPECT_NE(daemon_log().find(ros_topic + ": udp"), std::string::npos) << daemon_log();

  std::multimap<std::int64_t, twinspin_bus_Attitude> by_stamp;  // Attitude by its sample's stamp
  std::size_t received = 0, matched = 0, ambiguous = 0, turning = 0, level = 0;
  double worst_angle = 0.0, worst_rate = 0.0, worst_cov = 0.0, fastest = 0.0;
  std::int64_t last_stamp = 0;
  bool frame_ok = true, covariance_ok = true, stamps_increase = true;
  const auto take = [&] {
    attitude.take([&](const twinspin_bus_Attitude& a) { by_stamp.emplace(a.stamp_ns, a); });
    void* samples[16] = {};
    dds_sample_info_t infos[16];
    const dds_return_t n = dds_take(reader, samples, infos, 16, 16);
    const std::int64_t offset = daemon::realtime_offset_ns();
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto& m = *static_cast<const sensor_msgs_msg_dds__Imu_*>(samples[i]);
      ++received;
      frame_ok = frame_ok && m.header.frame_id != nullptr && std::string(m.header.frame_id) == "imu_link";
      const std::int64_t unix_ns = m.header.stamp.sec * 1'000'000'000LL + m.header.stamp.nanosec;
      stamps_increase = stamps_increase && unix_ns > last_stamp && m.header.stamp.nanosec < 1'000'000'000U;
      last_stamp = unix_ns;
      for (const double* cov :
           {m.orientation_covariance, m.angular_velocity_covariance, m.linear_acceleration_covariance}) {
        for (int k = 0; k < 9; ++k) {
          const bool diagonal = k % 4 == 0;
          covariance_ok = covariance_ok && std::isfinite(cov[k]) && (diagonal ? cov[k] > 0.0 : cov[k] == 0.0);
        }
      }
      // The Attitude of the same sample carries the same monotonic stamp, here moved by the
      // clocks' offset (both processes read the same clocks: agreement to microseconds). A
      // daemon running late stamps a burst of samples microseconds apart: then the stamp
      // names a few candidates, and the Imu must match one of them.
      const std::int64_t mono = unix_ns - offset;
      const Quat q_ros(m.orientation.w, m.orientation.x, m.orientation.y, m.orientation.z);
      const twinspin_bus_Attitude* best = nullptr;
      double best_angle = 1e9;
      std::size_t candidates = 0;
      for (auto it = by_stamp.lower_bound(mono - kStampTolerance_ns);
           it != by_stamp.end() && it->first <= mono + kStampTolerance_ns; ++it) {
        ++candidates;
        // Orientation: rotates FLU coordinates into ENU, i.e. C_b_n times the FLU axes
        const twinspin_bus_Attitude& a = it->second;
        const Quat q_b_n(a.q_b_n[0], a.q_b_n[1], a.q_b_n[2], a.q_b_n[3]);
        const Mat3 expected = q_b_n.normalized().toRotationMatrix() * flu_axes_in_b();
        const double angle = Eigen::AngleAxisd(Quat(expected).conjugate() * q_ros).angle();
        if (angle < best_angle) {
          best_angle = angle;
          best = &a;
        }
      }
      if (best == nullptr) continue;
      const twinspin_bus_Attitude& a = *best;
      ++matched;
      if (candidates > 1) ++ambiguous;
      worst_angle = std::max(worst_angle, best_angle);
      EXPECT_NEAR(q_ros.norm(), 1.0, 1e-9);
      // Covariance: (roll, pitch, heading) sigma squared about x, y, z of FLU
      const double* oc = m.orientation_covariance;
      for (const auto& [k, sigma] :
           {std::pair{0, a.sigma_euler_rad[2]}, std::pair{4, a.sigma_euler_rad[1]}, std::pair{8, a.sigma_euler_rad[0]}})
        worst_cov = std::max(worst_cov, std::abs(oc[k] - sigma * sigma) / (sigma * sigma));
      // Angular velocity: the corrected omega_ib_b in FLU; the Attitude has omega_nb_b,
      // which differs by the Earth rate (7.3e-5 rad/s)
      const Vec3 w_flu(m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z);
      const Vec3 w_nb_flu = flu_axes_in_b().transpose() * Vec3(a.omega_nb_b[0], a.omega_nb_b[1], a.omega_nb_b[2]);
      worst_rate = std::max(worst_rate, (w_flu - w_nb_flu).norm());
      fastest = std::max(fastest, w_flu.norm());
      if (std::abs(w_flu.z()) > 0.1) ++turning;  // turning about up: z of FLU
      // Specific force of the level vehicle (the turns keep it level): up, g
      if (std::abs(m.linear_acceleration.z - kStandardGravity) < 0.3) ++level;
    }
    if (n > 0) dds_return_loan(reader, samples, n);
    return matched >= 600 && turning >= 100;
  };
  EXPECT_TRUE(eventually(120.0, take)) << received << " received, " << matched << " matched, " << ambiguous
                                       << " ambiguous, " << turning << " while turning\n"
                                       << daemon_log();
  std::printf(
      "%zu Imu received, %zu matched with an Attitude (%zu of several stamped alike), %zu turning, %zu level; "
      "worst orientation %.3g rad, rate %.3g rad/s (fastest %.3f), relative covariance %.3g\n",
      received, matched, ambiguous, turning, level, worst_angle, worst_rate, fastest, worst_cov);
  EXPECT_TRUE(frame_ok);
  EXPECT_TRUE(stamps_increase);
  EXPECT_TRUE(covariance_ok) << "a covariance is negative, not finite, or not diagonal";
  EXPECT_LT(worst_angle, 1e-6) << "the orientation is not the attitude in ENU/FLU";
  EXPECT_LT(worst_cov, 1e-9);
  EXPECT_LT(worst_rate, 1e-4) << "the rate is not the body rate in FLU (fastest " << fastest << " rad/s)";
  EXPECT_GT(fastest, 0.15) << "the vehicle never turned: the rate check proves little";
  EXPECT_GT(level, matched * 9 / 10) << "the specific force of a level vehicle is not up in FLU";

  // AND on the wire it is plain XCDR1 little endian (encapsulation 0x0001, which
  // rmw_cyclonedds reads) in the ROS 2 layout: stamp, frame_id (length with the NUL), then
  // the doubles aligned to 8 from the payload's start; 4 + 320 bytes in all
  std::string wire;
  ASSERT_TRUE(eventually(30.0, [&] {
    ddsi_serdata* sd = nullptr;
    dds_sample_info_t info;
    if (dds_takecdr(raw, &sd, 1, &info, DDS_ANY_STATE) <= 0) return false;
    if (info.valid_data) {
      wire.resize(ddsi_serdata_size(sd));
      ddsi_serdata_to_ser(sd, 0, wire.size(), wire.data());
    }
    ddsi_serdata_unref(sd);
    return !wire.empty();
  }));
  ASSERT_EQ(wire.size(), 4U + 320U);
  EXPECT_EQ(wire.substr(0, 4), std::string("\x00\x01\x00\x00", 4)) << "not CDR little endian (XCDR1)";
  const auto u32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    std::memcpy(&v, wire.data() + 4 + at, sizeof v);
    return v;
  };
  const auto f64 = [&](std::size_t at) {
    double v = 0;
    std::memcpy(&v, wire.data() + 4 + at, sizeof v);
    return v;
  };
  EXPECT_LT(u32(4), 1'000'000'000U);  // stamp.nanosec
  EXPECT_EQ(u32(8), 9U);              // frame_id: 8 characters and the NUL
  EXPECT_EQ(wire.substr(4 + 12, 9), std::string("imu_link\0", 9));
  const Quat q(f64(48), f64(24), f64(32), f64(40));  // orientation x, y, z, w at 24
  EXPECT_NEAR(q.norm(), 1.0, 1e-9);
  EXPECT_GT(f64(56), 0.0);                            // orientation_covariance[0]
  EXPECT_GT(f64(248 + 64), 0.0);                      // linear_acceleration_covariance[8]
  EXPECT_NEAR(f64(224 + 16), kStandardGravity, 0.5);  // linear_acceleration.z
  EXPECT_EQ(daemon_.stop(30.0), 0) << daemon_log();
}

TEST_F(DaemonRos, DiagnosticsFromHealthOnRosDiagnostics) {
  ASSERT_FALSE(bus::roudi_running()) << "a RouDi runs on this machine: this test needs none";
  // GIVEN the shipped ros: section (diagnostics on) and Health at 2 Hz
  const std::string config = write_config({{"publish.health_hz", "2"}, {"publish.samples", "false"}});
  const daemon::DaemonConfig c = daemon::load_daemon_config(config);
  ASSERT_TRUE(c.publish.ros.diagnostics);
  // AND a plain reader of diagnostic_msgs/msg/DiagnosticArray on ROS's /diagnostics
  bus::DataDomain data(c.dds, false);
  const dds_entity_t topic = dds_create_topic(data.participant().get(), &diagnostic_msgs_msg_dds__DiagnosticArray__desc,
                                              "rt/diagnostics", nullptr, nullptr);
  ASSERT_GT(topic, 0) << dds_strretcode(topic);
  EXPECT_STREQ(diagnostic_msgs_msg_dds__DiagnosticArray__desc.m_typename,
               "diagnostic_msgs::msg::dds_::DiagnosticArray_");
  const dds_entity_t reader = dds_create_reader(data.participant().get(), topic, nullptr, nullptr);
  ASSERT_GT(reader, 0) << dds_strretcode(reader);
  start_daemon(config);
  ASSERT_TRUE(daemon_ready(60.0)) << daemon_log();

  // WHEN arrays arrive: THEN each has the six parts, valid levels, their numbers as values
  std::map<std::string, std::pair<int, std::map<std::string, std::string>>> parts;  // name -> level, values
  std::size_t arrays = 0;
  bool levels_ok = true;
  ASSERT_TRUE(eventually(60.0,
                         [&] {
                           void* samples[4] = {};
                           dds_sample_info_t infos[4];
                           const dds_return_t n = dds_take(reader, samples, infos, 4, 4);
                           for (dds_return_t i = 0; i < n; ++i) {
                             if (!infos[i].valid_data) continue;
                             const auto& a = *static_cast<const diagnostic_msgs_msg_dds__DiagnosticArray_*>(samples[i]);
                             ++arrays;
                             for (std::uint32_t k = 0; k < a.status._length; ++k) {
                               const auto& st = a.status._buffer[k];
                               levels_ok = levels_ok &&
                                           st.level <= diagnostic_msgs_msg_dds__DiagnosticStatus_Constants_STALE &&
                                           std::string(st.hardware_id) == "twinspin";
                               auto& [level, values] = parts[st.name];
                               level = st.level;
                               for (std::uint32_t v = 0; v < st.values._length; ++v)
                                 values[st.values._buffer[v].key] = st.values._buffer[v].value;
                             }
                           }
                           if (n > 0) dds_return_loan(reader, samples, n);
                           return arrays >= 3 && parts.count("twinspin: filter") > 0 &&
                                  parts["twinspin: filter"].second.count("filter_steps") > 0 &&
                                  parts["twinspin: filter"].second["filter_steps"] != "0";
                         }))
      << arrays << " arrays\n"
      << daemon_log();
  EXPECT_TRUE(levels_ok);
  for (const char* name : {"twinspin: imu_a", "twinspin: imu_b", "twinspin: encoders", "twinspin: motor",
                           "twinspin: filter", "twinspin: gnss"})
    EXPECT_EQ(parts.count(name), 1U) << name;
  // The simulated IMUs are fine: OK, with their sample counts
  EXPECT_EQ(parts["twinspin: imu_a"].first, diagnostic_msgs_msg_dds__DiagnosticStatus_Constants_OK);
  EXPECT_NE(parts["twinspin: imu_a"].second["samples"], "0");
  EXPECT_EQ(parts["twinspin: filter"].second.count("mean_nis"), 1U);
  EXPECT_EQ(daemon_.stop(30.0), 0) << daemon_log();
}

TEST_F(DaemonRos, OffInTheConfigNoWriter) {
  // GIVEN ros.enabled false
  const std::string config =
      write_config({{"sim.time_scale", "1"}, {"ros.enabled", "false"}, {"publish.samples", "false"}});
  ASSERT_FALSE(daemon::load_daemon_config(config).publish.ros.enabled);
  start_daemon(config);
  ASSERT_TRUE(daemon_ready(60.0)) << daemon_log();
  // THEN the data domain has no ROS topic
  EXPECT_NE(daemon_log().find(prefix_ + "samples: "), std::string::npos) << daemon_log();
  EXPECT_EQ(daemon_log().find("rt/"), std::string::npos) << daemon_log();
  EXPECT_EQ(daemon_.stop(30.0), 0) << daemon_log();
}
