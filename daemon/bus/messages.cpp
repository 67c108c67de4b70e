#include "daemon/bus/messages.h"

#include <algorithm>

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

std::string_view bank_text(std::uint8_t s) {
  switch (s) {
    case twinspin_bus_BANK_SINGLE: return "single";
    case twinspin_bus_BANK_CONVERGING: return "converging";
    case twinspin_bus_BANK_LOCKED: return "locked";
    case twinspin_bus_BANK_RESET: return "reset";
    default: return "unknown";
  }
}

twinspin_bus_Attitude to_attitude(const Estimate& e, const Vec3& omega_nb_b, Mode mode, std::int64_t stamp_ns,
                                  std::uint64_t seq) {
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
  put3(a.omega_nb_b, omega_nb_b);
  a.mode = to_bus(mode);
  return a;
}

twinspin_bus_ErrorEstimates to_estimates(const Estimate& e, Mode mode, std::int64_t stamp_ns, std::uint64_t seq) {
  twinspin_bus_ErrorEstimates m{};
  m.t = e.t;
  m.stamp_ns = stamp_ns;
  m.seq = seq;
  for (int i = 0; i < state::kN; ++i) {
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

}  // namespace twinspin::bus
