#include "daemon/bus/messages.h"

#include <algorithm>
#include <optional>

namespace twinspin::bus {

namespace {
void put3(double out[3], const Vec3& v) {
  out[0] = v.x();
  out[1] = v.y();
  out[2] = v.z();
}
}  // namespace

std::uint8_t to_bus(Mode m) {
  switch (m) {
    case Mode::kAlignment: return twinspin_bus_MODE_ALIGNMENT;
    case Mode::kAutonomous: return twinspin_bus_MODE_AUTONOMOUS;
    case Mode::kGnssAided: return twinspin_bus_MODE_GNSS_AIDED;
  }
  return twinspin_bus_MODE_ALIGNMENT;
}

std::string_view mode_text(std::uint8_t m) {
  switch (m) {
    case twinspin_bus_MODE_ALIGNMENT: return "alignment";
    case twinspin_bus_MODE_AUTONOMOUS: return "autonomous";
    case twinspin_bus_MODE_GNSS_AIDED: return "gnss_aided";
    default: return "unknown";
  }
}

std::string_view device_text(std::uint8_t s) {
  switch (s) {
    case twinspin_bus_DEVICE_OK: return "ok";
    case twinspin_bus_DEVICE_DEGRADED: return "degraded";
    case twinspin_bus_DEVICE_LOST: return "lost";
    case twinspin_bus_DEVICE_STOPPED: return "stopped";
    default: return "unknown";
  }
}

std::string_view motor_failure_text(std::uint8_t f) {
  switch (f) {
    case twinspin_bus_MOTOR_NO_FAILURE: return "none";
    case twinspin_bus_MOTOR_DRIVER_FAILED: return "driver failed";
    case twinspin_bus_MOTOR_STALLED: return "stalled";
    default: return "unknown";
  }
}

std::string_view backend_text(std::uint8_t b) {
  switch (b) {
    case twinspin_bus_BACKEND_SIMULATOR: return "simulator";
    case twinspin_bus_BACKEND_REPLAY: return "replay";
    case twinspin_bus_BACKEND_RIG: return "rig";
    case twinspin_bus_BACKEND_EMULATED_RIG: return "emulated rig";
    default: return "unknown";
  }
}

std::string_view realtime_text(std::uint8_t r) {
  switch (r) {
    case twinspin_bus_REALTIME_NOT_REQUESTED: return "not requested";
    case twinspin_bus_REALTIME_ON: return "on";
    case twinspin_bus_REALTIME_SCHED_REFUSED: return "SCHED_FIFO refused";
    case twinspin_bus_REALTIME_MLOCK_REFUSED: return "mlockall refused";
    case twinspin_bus_REALTIME_REFUSED: return "refused";
    default: return "unknown";
  }
}

std::string_view bank_text(std::uint8_t s) {
  switch (s) {
    case twinspin_bus_BANK_SINGLE: return "single";
    case twinspin_bus_BANK_CONVERGING: return "converging";
    case twinspin_bus_BANK_LOCKED: return "locked";
    case twinspin_bus_BANK_RESET: return "reset";
    default: return "unknown";
  }
}

std::uint8_t to_bus(AlignmentWait w) {
  switch (w) {
    case AlignmentWait::kReady: return twinspin_bus_ALIGN_READY;
    case AlignmentWait::kNotAligning: return twinspin_bus_ALIGN_NOT_ALIGNING;
    case AlignmentWait::kStillnessUnknown: return twinspin_bus_ALIGN_STILLNESS_UNKNOWN;
    case AlignmentWait::kVehicleMoving: return twinspin_bus_ALIGN_VEHICLE_MOVING;
    case AlignmentWait::kLevelling: return twinspin_bus_ALIGN_LEVELLING;
    case AlignmentWait::kTiltSigma: return twinspin_bus_ALIGN_TILT_SIGMA;
  }
  return twinspin_bus_ALIGN_READY;
}

std::optional<AlignmentWait> alignment_wait_from_bus(std::uint8_t w) {
  switch (w) {
    case twinspin_bus_ALIGN_READY: return AlignmentWait::kReady;
    case twinspin_bus_ALIGN_NOT_ALIGNING: return AlignmentWait::kNotAligning;
    case twinspin_bus_ALIGN_STILLNESS_UNKNOWN: return AlignmentWait::kStillnessUnknown;
    case twinspin_bus_ALIGN_VEHICLE_MOVING: return AlignmentWait::kVehicleMoving;
    case twinspin_bus_ALIGN_LEVELLING: return AlignmentWait::kLevelling;
    case twinspin_bus_ALIGN_TILT_SIGMA: return AlignmentWait::kTiltSigma;
    default: return std::nullopt;
  }
}

std::string_view alignment_wait_text(std::uint8_t w) {
  const std::optional<AlignmentWait> a = alignment_wait_from_bus(w);
  return a ? alignment_wait_text(*a) : "unknown";
}

std::string_view calibration_text(std::uint8_t s) {
  switch (s) {
    case twinspin_bus_CALIBRATION_IDLE: return "idle";
    case twinspin_bus_CALIBRATION_RUNNING: return "running";
    case twinspin_bus_CALIBRATION_DONE: return "done";
    case twinspin_bus_CALIBRATION_FAILED: return "failed";
    default: return "unknown";
  }
}

std::string_view calibration_failure_text(std::uint8_t f) {
  switch (f) {
    case twinspin_bus_CALIBRATION_NO_FAILURE: return "";
    case twinspin_bus_CALIBRATION_VEHICLE_MOVED: return "vehicle moved";
    case twinspin_bus_CALIBRATION_RATE_NOT_REACHED: return "tables did not reach the rate";
    case twinspin_bus_CALIBRATION_RATE_LOST: return "a table left the rate";
    case twinspin_bus_CALIBRATION_FIT_REFUSED: return "fit refused";
    case twinspin_bus_CALIBRATION_IMU_MISSING: return "IMU missing";
    case twinspin_bus_CALIBRATION_CANCELLED: return "cancelled";
    default: return "unknown";
  }
}

std::string_view prior_text(std::uint8_t p) {
  switch (p) {
    case twinspin_bus_PRIOR_OFF: return "off";
    case twinspin_bus_PRIOR_LOADED: return "loaded";
    case twinspin_bus_PRIOR_NO_FILE: return "no file";
    case twinspin_bus_PRIOR_CORRUPT: return "corrupt";
    case twinspin_bus_PRIOR_OTHER_FORMAT: return "other format";
    case twinspin_bus_PRIOR_FOREIGN_RIG: return "foreign rig";
    case twinspin_bus_PRIOR_TOO_OLD: return "too old";
    case twinspin_bus_PRIOR_UNUSABLE: return "unusable";
    case twinspin_bus_PRIOR_FROM_FUTURE: return "from the future";
    default: return "unknown";
  }
}

std::string_view gnss_source_text(std::uint8_t s) {
  switch (s) {
    case twinspin_bus_GNSS_SOURCE_NONE: return "none";
    case twinspin_bus_GNSS_SOURCE_SIM: return "sim";
    case twinspin_bus_GNSS_SOURCE_BUS: return "bus";
    case twinspin_bus_GNSS_SOURCE_GPSD: return "gpsd";
    default: return "unknown";
  }
}

std::string_view gnss_fix_text(std::uint8_t m) {
  switch (m) {
    case twinspin_bus_GNSS_FIX_NOT_SEEN: return "not seen";
    case twinspin_bus_GNSS_FIX_NONE: return "no fix";
    case twinspin_bus_GNSS_FIX_2D: return "2D";
    case twinspin_bus_GNSS_FIX_3D: return "3D";
    default: return "unknown";
  }
}

twinspin_bus_Attitude to_attitude(const AttitudeEstimate& e, std::int64_t stamp_ns, std::uint64_t seq) {
  twinspin_bus_Attitude a{};
  a.t = e.t;
  a.stamp_ns = stamp_ns;
  a.seq = seq;
  a.q_b_n[0] = e.q_b_n.w();
  a.q_b_n[1] = e.q_b_n.x();
  a.q_b_n[2] = e.q_b_n.y();
  a.q_b_n[3] = e.q_b_n.z();
  a.euler_rad[0] = e.euler.heading;
  a.euler_rad[1] = e.euler.pitch;
  a.euler_rad[2] = e.euler.roll;
  a.sigma_euler_rad[0] = e.sigma_euler.heading;
  a.sigma_euler_rad[1] = e.sigma_euler.pitch;
  a.sigma_euler_rad[2] = e.sigma_euler.roll;
  put3(a.omega_nb_b, e.omega_nb_b);
  a.mode = to_bus(e.mode);
  return a;
}

twinspin_bus_ErrorEstimates to_estimates(const Estimate& e, Mode mode, std::int64_t stamp_ns, std::uint64_t seq) {
  twinspin_bus_ErrorEstimates m{};
  m.t = e.t;
  m.stamp_ns = stamp_ns;
  m.seq = seq;
  // The bus type carries every model state (its STATE_COUNT): MODEL.md §5 and §11.
  static_assert(twinspin_bus_STATE_COUNT == state::kN);
  for (int i = 0; i < twinspin_bus_STATE_COUNT; ++i) {
    m.x[i] = e.x[i];
    m.sigma[i] = e.sigma[i];
  }
  m.theta = e.theta;
  m.sigma_theta = e.sigma_theta;
  m.bank_size = static_cast<std::uint32_t>(std::min(e.bank_size, kMaxBankSize));
  std::copy(e.bank_theta.begin(), e.bank_theta.end(), m.bank_theta);
  std::copy(e.bank_weights.begin(), e.bank_weights.end(), m.bank_weights);
  switch (e.bank_status) {
    case BankStatus::kSingle: m.bank_status = twinspin_bus_BANK_SINGLE; break;
    case BankStatus::kConverging: m.bank_status = twinspin_bus_BANK_CONVERGING; break;
    case BankStatus::kLocked: m.bank_status = twinspin_bus_BANK_LOCKED; break;
    case BankStatus::kReset: m.bank_status = twinspin_bus_BANK_RESET; break;
  }
  m.mode = to_bus(mode);
  return m;
}

twinspin_bus_SyncedSample to_sample(const SyncedSample& s, std::int64_t stamp_ns, std::uint64_t seq) {
  twinspin_bus_SyncedSample m{};
  m.t = s.t;
  m.stamp_ns = stamp_ns;
  m.seq = seq;
  put3(m.gyro_a, s.gyro_a);
  put3(m.acc_a, s.acc_a);
  put3(m.gyro_b, s.gyro_b);
  put3(m.acc_b, s.acc_b);
  m.enc_a = s.enc_a;
  m.enc_b = s.enc_b;
  m.temp_a = s.temp_a;
  m.temp_b = s.temp_b;
  m.valid_a = s.valid_a;
  m.valid_b = s.valid_b;
  return m;
}

SyncedSample from_sample(const twinspin_bus_SyncedSample& m) {
  SyncedSample s;
  s.t = m.t;
  s.gyro_a = Vec3(m.gyro_a[0], m.gyro_a[1], m.gyro_a[2]);
  s.acc_a = Vec3(m.acc_a[0], m.acc_a[1], m.acc_a[2]);
  s.gyro_b = Vec3(m.gyro_b[0], m.gyro_b[1], m.gyro_b[2]);
  s.acc_b = Vec3(m.acc_b[0], m.acc_b[1], m.acc_b[2]);
  s.enc_a = m.enc_a;
  s.enc_b = m.enc_b;
  s.temp_a = m.temp_a;
  s.temp_b = m.temp_b;
  s.valid_a = m.valid_a;
  s.valid_b = m.valid_b;
  return s;
}

twinspin_bus_GnssSample to_gnss_sample(const GnssFix& fix, std::int64_t stamp_ns, std::uint64_t seq,
                                       std::uint8_t source) {
  twinspin_bus_GnssSample m{};
  m.t = fix.t;
  m.stamp_ns = stamp_ns;
  m.seq = seq;
  m.latitude_rad = fix.lat;
  m.longitude_rad = fix.lon;
  m.height_m = fix.h;
  put3(m.velocity_enu, fix.v_n);
  m.sigma_position_m = fix.sigma_p;
  m.sigma_velocity_mps = fix.sigma_v;
  m.source = source;
  return m;
}

GnssFix from_gnss_sample(const twinspin_bus_GnssSample& m) {
  GnssFix f;
  f.t = m.t;
  f.lat = m.latitude_rad;
  f.lon = m.longitude_rad;
  f.h = m.height_m;
  f.v_n = Vec3(m.velocity_enu[0], m.velocity_enu[1], m.velocity_enu[2]);
  f.sigma_p = m.sigma_position_m;
  f.sigma_v = m.sigma_velocity_mps;
  return f;
}

}  // namespace twinspin::bus
