#include "daemon/client/text.h"

#include <fmt/format.h>

#include "daemon/bus/messages.h"
#include "fusion/units.h"

namespace twinspin::client {

namespace {
double deg(double rad) { return rad / kDeg; }
}  // namespace

std::string attitude_text(const twinspin_bus_Attitude& a) {
  return fmt::format(
      "t {:10.3f} s  {:10}  heading {:8.3f}  pitch {:7.3f}  roll {:7.3f} deg  (1-sigma {:.3f} {:.3f} {:.3f})", a.t,
      bus::mode_text(a.mode), deg(a.euler_rad[0]), deg(a.euler_rad[1]), deg(a.euler_rad[2]), deg(a.sigma_euler_rad[0]),
      deg(a.sigma_euler_rad[1]), deg(a.sigma_euler_rad[2]));
}

std::string estimates_text(const twinspin_bus_ErrorEstimates& e) {
  return fmt::format(
      "t {:10.3f} s  eps_a [{:7.2f} {:7.2f} {:7.2f}]  eps_b [{:7.2f} {:7.2f} {:7.2f}] deg/h  delta {:.4f} deg  "
      "theta {:.3g} deg/s^2/rtHz  bank {} ({})",
      e.t, e.x[11] / kDph, e.x[12] / kDph, e.x[13] / kDph, e.x[23] / kDph, e.x[24] / kDph, e.x[25] / kDph, deg(e.x[26]),
      deg(e.theta), e.bank_size, bus::bank_text(e.bank_status));
}

std::string health_text(const twinspin_bus_Health& h) {
  return fmt::format(
      "t {:10.3f} s  {}  imu_a {} ({} invalid)  imu_b {} ({} invalid)  motor {}  queue {}/{} ({} dropped)  "
      "filter steps {} NIS {:.3f}  cpu {:.1f} %  gnss fixes {}  commands {} ({} refused, {} rate-limited, {} repeats)  "
      "up {:.0f} s",
      h.t, bus::mode_text(h.mode), bus::device_text(h.imu_a.state), h.imu_a.invalid, bus::device_text(h.imu_b.state),
      h.imu_b.invalid, bus::device_text(h.motor.state), h.sample_queue.fill, h.sample_queue.capacity,
      h.sample_queue.drops, h.filter_steps, h.filter_nis, 100.0 * h.cpu_load, h.gnss_fixes, h.commands,
      h.commands_refused, h.commands_rate_limited, h.commands_repeated, h.uptime_s);
}

std::string backend_text(const twinspin_bus_Health& h) {
  const auto imu = [](const twinspin_bus_ImuHealth& i) {
    return fmt::format("{} FIFO overflows, {} bus errors, lost {} times", i.fifo_overflows, i.bus_errors,
                       i.lost_events);
  };
  return fmt::format(
      "{} (real-time scheduling {})  imu_a {}  imu_b {}  encoder counts lost A {} B {}  tables {} ({}, {} stalls, "
      "{} missed steps)",
      bus::backend_text(h.backend), bus::realtime_text(h.realtime), imu(h.imu_a), imu(h.imu_b), h.encoder_a.lost_counts,
      h.encoder_b.lost_counts, bus::device_text(h.motor.state), bus::motor_failure_text(h.motor.failure),
      h.motor.stalls, h.motor.missed_steps);
}

std::string alignment_text(const twinspin_bus_AlignmentHealth& a) {
  const char* still = !a.still_known ? "stillness unknown" : a.still ? "still" : "moving";
  if (!a.aligning) return fmt::format("not aligning; vehicle {} (body rate {:.3f} deg/s RMS)", still, deg(a.rate_rms));
  return fmt::format("aligning: waiting for {}; {:.1f} s of still data, tilt 1-sigma {:.3f} deg; vehicle {}",
                     a.waiting_for == twinspin_bus_ALIGN_READY ? std::string_view("the command `mode autonomous`")
                                                               : bus::alignment_wait_text(a.waiting_for),
                     a.elapsed_s, deg(a.tilt_sigma_rad), still);
}

std::string calibration_text(const twinspin_bus_CalibrationHealth& c) {
  const std::string tables = fmt::format("tables in use: largest correction A {:.3f} deg, B {:.3f} deg",
                                         deg(c.correction_a), deg(c.correction_b));
  switch (c.state) {
    case twinspin_bus_CALIBRATION_RUNNING:
      return fmt::format("encoders running {:.0f} % ({:.4g} s at {:.4g} deg/s)", 100.0 * c.progress, c.duration_s,
                         deg(c.table_rate));
    case twinspin_bus_CALIBRATION_DONE:
      return fmt::format("encoders done: fit residual RMS A {:.4f} deg, B {:.4f} deg; {}", deg(c.residual_rms_a),
                         deg(c.residual_rms_b), tables);
    case twinspin_bus_CALIBRATION_FAILED:
      return fmt::format("encoders failed: {}; {}", bus::calibration_failure_text(c.failure), tables);
    default: return fmt::format("encoders idle; {}", tables);
  }
}

std::string state_text(const twinspin_bus_StateHealth& s) {
  std::string out = fmt::format("prior {}", bus::prior_text(s.prior));
  if (s.prior == twinspin_bus_PRIOR_LOADED) out += fmt::format(" (saved {:.0f} s before the start)", s.prior_age_s);
  if (s.prior != twinspin_bus_PRIOR_OFF) {
    out += fmt::format("; {} saves ({} failed), last {:.1f} ms at t {:.1f} s", s.saves, s.save_failures,
                       1e3 * s.last_save_duration_s, s.last_save_t);
  }
  return out;
}

std::string estimator_text(const twinspin_bus_EstimatorHealth& e) {
  return fmt::format(
      "{} invalid samples, {} gaps ({:.3f} s)  bank {} outlier steps, {} resets  tilt updates {} used, {} skipped, "
      "{} rejected, {} recovering  Earth-rate updates {} used, {} rejected",
      e.invalid_samples, e.gaps, e.gap_time_s, e.bank_outliers, e.bank_resets, e.gravity_used, e.gravity_skipped,
      e.gravity_rejected, e.gravity_recovered, e.earth_rate_used, e.earth_rate_rejected);
}

std::string gnss_text(const twinspin_bus_GnssHealth& g) {
  std::string out = fmt::format("source {}", bus::gnss_source_text(g.source));
  if (g.source == twinspin_bus_GNSS_SOURCE_GPSD) {
    out += fmt::format(" ({}, {} connects, {} refused, {} read errors; {} reports, {} unusable{})",
                       g.connected ? "connected" : "NOT connected", g.connects, g.connect_failures, g.read_errors,
                       g.reports, g.unusable, g.receive_time ? "; placed at receive time" : "");
  }
  out += fmt::format(", fix {}", bus::gnss_fix_text(g.fix_mode));
  if (g.satellites_visible > 0) out += fmt::format(", {}/{} satellites", g.satellites_used, g.satellites_visible);
  out += fmt::format(
      "; {}{}; fixes {} ({} invalid, {} unused, refused {} future / {} stale / {} speed), estimator used {}, "
      "rejected {} gate / {} accuracy, dropped {}",
      g.aided ? "aided" : "not aided", g.requested && !g.aided ? " (requested)" : "", g.received, g.invalid, g.unused,
      g.refused_future, g.refused_stale, g.refused_speed, g.used, g.rejected_gate, g.rejected_accuracy, g.dropped);
  if (g.last_fix_age_s >= 0.0) out += fmt::format("; last fix {:.1f} s ago", g.last_fix_age_s);
  if (g.aided) {
    out += fmt::format("; NIS {:.2f}, velocity sigma {:.3f} {:.3f} m/s", g.last_nis, g.sigma_velocity_mps[0],
                       g.sigma_velocity_mps[1]);
  }
  return out;
}

std::string sample_text(const twinspin_bus_SyncedSample& s) {
  return fmt::format(
      "t {:10.3f} s  gyro_a [{:9.5f} {:9.5f} {:9.5f}] gyro_b [{:9.5f} {:9.5f} {:9.5f}] rad/s  "
      "enc {:8.4f} {:8.4f} rad  valid {}{}",
      s.t, s.gyro_a[0], s.gyro_a[1], s.gyro_a[2], s.gyro_b[0], s.gyro_b[1], s.gyro_b[2], s.enc_a, s.enc_b,
      s.valid_a ? 'a' : '-', s.valid_b ? 'b' : '-');
}

}  // namespace twinspin::client
