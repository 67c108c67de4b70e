#include "daemon/bus/json.h"

#include <cmath>

#include <fmt/format.h>

#include "daemon/bus/messages.h"
#include "fusion/state_layout.h"

namespace twinspin::bus {

namespace {

// JSON has no NaN or infinity: null.
std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.17g}", v) : "null"; }

std::string array(const double* v, std::size_t n) {
  std::string s = "[";
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) s += ", ";
    s += num(v[i]);
  }
  return s + "]";
}

std::string header(const char* type, double t, long long stamp_ns, unsigned long long seq) {
  return fmt::format(R"({{"type": "{}", "t": {}, "stamp_ns": {}, "seq": {})", type, num(t), stamp_ns, seq);
}

std::string imu(const twinspin_bus_ImuHealth& h) {
  return fmt::format(
      R"({{"state": "{}", "samples": {}, "invalid": {}, "fifo_overflows": {}, "bus_errors": {}, "lost_events": {}}})",
      device_text(h.state), h.samples, h.invalid, h.fifo_overflows, h.bus_errors, h.lost_events);
}

std::string encoder(const twinspin_bus_EncoderHealth& h) {
  return fmt::format(R"({{"state": "{}", "samples": {}, "lost_counts": {}}})", device_text(h.state), h.samples,
                     h.lost_counts);
}

std::string estimator(const twinspin_bus_EstimatorHealth& e) {
  return fmt::format(
      R"({{"invalid_samples": {}, "gaps": {}, "gap_time_s": {}, "bank_outliers": {}, "bank_resets": {}, )"
      R"("gravity_used": {}, "gravity_skipped": {}, "gravity_rejected": {}, "gravity_recovered": {}, )"
      R"("earth_rate_used": {}, "earth_rate_rejected": {}}})",
      e.invalid_samples, e.gaps, num(e.gap_time_s), e.bank_outliers, e.bank_resets, e.gravity_used, e.gravity_skipped,
      e.gravity_rejected, e.gravity_recovered, e.earth_rate_used, e.earth_rate_rejected);
}

std::string alignment(const twinspin_bus_AlignmentHealth& a) {
  return fmt::format(
      R"({{"aligning": {}, "still": {}, "still_known": {}, "waiting_for": "{}", "elapsed_s": {}, "tilt_sigma": {}, )"
      R"("accel_bias_sigma": {}, "rate_rms": {}}})",
      a.aligning, a.still, a.still_known, alignment_wait_text(a.waiting_for), num(a.elapsed_s), num(a.tilt_sigma_rad),
      num(a.accel_bias_sigma_mps2), num(a.rate_rms));
}

std::string calibration(const twinspin_bus_CalibrationHealth& c) {
  return fmt::format(
      R"({{"state": "{}", "failure": "{}", "progress": {}, "duration_s": {}, "table_rate": {}, "residual_rms_a": {}, )"
      R"("residual_rms_b": {}, "correction_a": {}, "correction_b": {}}})",
      calibration_text(c.state), calibration_failure_text(c.failure), num(c.progress), num(c.duration_s),
      num(c.table_rate), num(c.residual_rms_a), num(c.residual_rms_b), num(c.correction_a), num(c.correction_b));
}

std::string state(const twinspin_bus_StateHealth& s) {
  return fmt::format(
      R"({{"prior": "{}", "prior_age_s": {}, "saves": {}, "save_failures": {}, "last_save_duration_s": {}, )"
      R"("last_save_t": {}}})",
      prior_text(s.prior), num(s.prior_age_s), s.saves, s.save_failures, num(s.last_save_duration_s),
      num(s.last_save_t));
}

std::string gnss(const twinspin_bus_GnssHealth& g) {
  return fmt::format(
      R"({{"received": {}, "invalid": {}, "unused": {}, "refused_future": {}, "refused_stale": {}, )"
      R"("refused_speed": {}, "given": {}, "used": {}, "rejected_gate": {}, )"
      R"("rejected_accuracy": {}, "dropped": {}, "requested": {}, "aided": {}, "last_fix_age_s": {}, "last_nis": {}, )"
      R"("innovation_en": {}, "sigma_velocity_mps": {}, "source": "{}", "fix_mode": "{}", "satellites_used": {}, )"
      R"("satellites_visible": {}, "connected": {}, "connects": {}, "connect_failures": {}, "reports": {}, )"
      R"("unusable": {}, "read_errors": {}, "receive_time": {}}})",
      g.received, g.invalid, g.unused, g.refused_future, g.refused_stale, g.refused_speed, g.given, g.used,
      g.rejected_gate, g.rejected_accuracy, g.dropped, g.requested, g.aided, num(g.last_fix_age_s), num(g.last_nis),
      array(g.innovation_en, 2), array(g.sigma_velocity_mps, 2), gnss_source_text(g.source), gnss_fix_text(g.fix_mode),
      g.satellites_used, g.satellites_visible, g.connected, g.connects, g.connect_failures, g.reports, g.unusable,
      g.read_errors, g.receive_time);
}

}  // namespace

std::string to_json(const twinspin_bus_Attitude& m) {
  return header("attitude", m.t, m.stamp_ns, m.seq) +
         fmt::format(R"(, "mode": "{}", "q_b_n": {}, "heading": {}, "pitch": {}, "roll": {}, "sigma_heading": {}, )"
                     R"("sigma_pitch": {}, "sigma_roll": {}, "omega_nb_b": {}}})",
                     mode_text(m.mode), array(m.q_b_n, 4), num(m.euler_rad[0]), num(m.euler_rad[1]),
                     num(m.euler_rad[2]), num(m.sigma_euler_rad[0]), num(m.sigma_euler_rad[1]),
                     num(m.sigma_euler_rad[2]), array(m.omega_nb_b, 3));
}

std::string to_json(const twinspin_bus_ErrorEstimates& m) {
  std::string states;
  const auto& names = state::names();
  // The bus type carries every model state (STATE_COUNT == state::kN, messages.cpp).
  for (std::size_t i = 0; i < static_cast<std::size_t>(twinspin_bus_STATE_COUNT); ++i) {
    if (i > 0) states += ", ";
    states += fmt::format(R"("{}": [{}, {}])", names[i], num(m.x[i]), num(m.sigma[i]));
  }
  const std::size_t bank = std::min<std::size_t>(m.bank_size, twinspin_bus_BANK_MAX);
  return header("estimates", m.t, m.stamp_ns, m.seq) +
         fmt::format(R"(, "mode": "{}", "states": {{{}}}, "theta": {}, "sigma_theta": {}, "bank_size": {}, )"
                     R"("bank_status": "{}", "bank_theta": {}, "bank_weights": {}}})",
                     mode_text(m.mode), states, num(m.theta), num(m.sigma_theta), m.bank_size, bank_text(m.bank_status),
                     array(m.bank_theta, bank), array(m.bank_weights, bank));
}

std::string to_json(const twinspin_bus_Health& m) {
  return header("health", m.t, m.stamp_ns, m.seq) +
         fmt::format(
             R"(, "mode": "{}", "imu_a": {}, "imu_b": {}, "encoder_a": {}, "encoder_b": {}, )"
             R"("motor": {{"state": "{}", "faults": {}, "failure": "{}", "stalls": {}, "missed_steps": {}}}, "sample_queue": {{"fill": {}, "capacity": {}, )"
             R"("drops": {}}}, "filter_steps": {}, "pseudo_updates": {}, "filter_nis": {}, "uptime_s": {}, "cpu_load": {}, )"
             R"("write_errors": {}, "gnss_fixes": {}, "commands": {}, "commands_refused": {}, "commands_repeated": {}, )"
             R"("commands_rate_limited": {}, "alignment": {}, "calibration": {}, )"
             R"("state": {}, "gnss": {}, "backend": "{}", "realtime": "{}", "estimator": {}}})",
             mode_text(m.mode), imu(m.imu_a), imu(m.imu_b), encoder(m.encoder_a), encoder(m.encoder_b),
             device_text(m.motor.state), m.motor.faults, motor_failure_text(m.motor.failure), m.motor.stalls,
             m.motor.missed_steps, m.sample_queue.fill, m.sample_queue.capacity, m.sample_queue.drops, m.filter_steps,
             m.pseudo_updates, num(m.filter_nis), num(m.uptime_s), num(m.cpu_load), m.write_errors, m.gnss_fixes,
             m.commands, m.commands_refused, m.commands_repeated, m.commands_rate_limited, alignment(m.alignment),
             calibration(m.calibration), state(m.state), gnss(m.gnss), backend_text(m.backend),
             realtime_text(m.realtime), estimator(m.estimator));
}

std::string to_json(const twinspin_bus_SyncedSample& m) {
  return header("sample", m.t, m.stamp_ns, m.seq) +
         fmt::format(R"(, "gyro_a": {}, "acc_a": {}, "gyro_b": {}, "acc_b": {}, "enc_a": {}, "enc_b": {}, )"
                     R"("temp_a": {}, "temp_b": {}, "valid_a": {}, "valid_b": {}}})",
                     array(m.gyro_a, 3), array(m.acc_a, 3), array(m.gyro_b, 3), array(m.acc_b, 3), num(m.enc_a),
                     num(m.enc_b), num(m.temp_a), num(m.temp_b), m.valid_a, m.valid_b);
}

}  // namespace twinspin::bus
