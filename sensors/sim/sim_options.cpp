#include "sensors/sim/sim_options.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

namespace twinspin::sim {

namespace {

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw std::invalid_argument(field + ": " + what);
}

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

void require_nonneg(const std::string& field, double v) {
  if (!std::isfinite(v) || v < 0.0) fail(field, "must be a finite number >= 0, got " + num(v));
}

void require_nonneg(const std::string& field, const Vec3& v) {
  for (int i = 0; i < 3; ++i) require_nonneg(field, v[i]);
}

void require_finite(const std::string& field, double v) {
  if (!std::isfinite(v)) fail(field, "must be finite, got " + num(v));
}

void validate_law(const std::string& field, const motor::ModulationLaw& law) {
  require_finite(field + ".amplitude", law.amplitude);
  require_finite(field + ".rate", law.rate);
  require_finite(field + ".phase", law.phase);
  if (law.kind == motor::ModulationLaw::Kind::kSine && (!std::isfinite(law.period) || law.period <= 0.0)) {
    fail(field + ".period", "must be > 0 s, got " + num(law.period));
  }
}

void validate_errors(const std::string& field, const ImuErrors& e) {
  for (int i = 0; i < 3; ++i) {
    require_finite(field + ".gyro_bias0", e.gyro_bias0[i]);
    require_finite(field + ".scale", e.scale[i]);
    require_finite(field + ".accel_bias", e.accel_bias[i]);
  }
  const Misalignment& m = e.misalignment;
  for (const double a : {m.x_y, m.x_z, m.y_x, m.y_z, m.z_x, m.z_y}) require_finite(field + ".misalignment", a);
  if (std::abs(e.forward().determinant()) < 1e-6) fail(field, "forward matrix (E + dK) C_p_s is singular");
}

void validate_harmonics(const std::string& field, const std::vector<EncoderHarmonic>& hs) {
  for (const EncoderHarmonic& h : hs) {
    if (h.k < 1) fail(field, "harmonic number k must be >= 1, got " + std::to_string(h.k));
    require_finite(field + ".a", h.a);
    require_finite(field + ".b", h.b);
  }
}

}  // namespace

void validate(const SimOptions& o) {
  if (!std::isfinite(o.rate_hz) || o.rate_hz < 100.0 || o.rate_hz > 1000.0) {
    fail("rate_hz", "must be in [100, 1000] Hz, got " + num(o.rate_hz));
  }
  if (!std::isfinite(o.duration) || o.duration <= 0.0 || o.duration > 1e7) {
    fail("duration", "must be in (0, 1e7] s, got " + num(o.duration));
  }
  if (std::floor(o.duration * o.rate_hz + 1e-6) < 1.0) fail("duration", "shorter than one sample interval");
  if (!std::isfinite(o.lat) || std::abs(o.lat) > 89.0 * kDeg)
    fail("lat", "must be within +-89 deg, got " + num(o.lat) + " rad");
  require_finite("lon", o.lon);
  if (!std::isfinite(o.height) || o.height < -1e4 || o.height > 1e5) fail("height", "must be in [-1e4, 1e5] m");
  validate(o.profile);
  validate_law("table_a", o.table_a);
  validate_law("table_b", o.table_b);

  require_nonneg("error_sigmas.gyro_bias", o.error_sigmas.gyro_bias);
  require_nonneg("error_sigmas.misalignment", o.error_sigmas.misalignment);
  require_nonneg("error_sigmas.scale", o.error_sigmas.scale);
  require_nonneg("error_sigmas.accel_bias", o.error_sigmas.accel_bias);
  require_nonneg("delta_sigma", o.delta_sigma);
  if (o.imu_a_errors) validate_errors("imu_a_errors", *o.imu_a_errors);
  if (o.imu_b_errors) validate_errors("imu_b_errors", *o.imu_b_errors);
  if (o.delta) require_finite("delta", *o.delta);
  require_nonneg("theta", o.theta);
  require_nonneg("theta_after_step", o.theta_after_step);
  if (std::isnan(o.theta_step_time) || o.theta_step_time < 0.0) {
    fail("theta_step_time", "must be >= 0 s (infinity = no step), got " + num(o.theta_step_time));
  }
  require_nonneg("gyro_noise_a", o.gyro_noise_a);
  require_nonneg("gyro_noise_b", o.gyro_noise_b);
  require_nonneg("accel_noise_a", o.accel_noise_a);
  require_nonneg("accel_noise_b", o.accel_noise_b);
  if (!std::isfinite(o.noise_reference_rate_hz) || o.noise_reference_rate_hz <= 0.0) {
    fail("noise_reference_rate_hz", "must be > 0 Hz, got " + num(o.noise_reference_rate_hz));
  }
  require_nonneg("encoder_noise", o.encoder_noise);
  require_nonneg("encoder_resolution", o.encoder_resolution);
  validate_harmonics("encoder_harmonics_a", o.encoder_harmonics_a);
  validate_harmonics("encoder_harmonics_b", o.encoder_harmonics_b);
  require_finite("temperature", o.temperature);
  require_finite("temperature_rate", o.temperature_rate);
  if (!o.gyro_temp_coeff_a.allFinite()) fail("gyro_temp_coeff_a", "must be finite");
  if (!o.gyro_temp_coeff_b.allFinite()) fail("gyro_temp_coeff_b", "must be finite");
  require_nonneg("gyro_g_sensitivity_sigma", o.gyro_g_sensitivity_sigma);
  if (o.gyro_g_sensitivity_sigma > 10.0 * kDpsPerG) {
    fail("gyro_g_sensitivity_sigma",
         "must be <= 10 deg/s/g, got " + num(o.gyro_g_sensitivity_sigma / kDpsPerG) + " deg/s/g");
  }
  if (o.gyro_g_sensitivity_a && !o.gyro_g_sensitivity_a->allFinite()) fail("gyro_g_sensitivity_a", "must be finite");
  if (o.gyro_g_sensitivity_b && !o.gyro_g_sensitivity_b->allFinite()) fail("gyro_g_sensitivity_b", "must be finite");
  require_finite("time_offset_b", o.time_offset_b);
  require_finite("time_offset_b_drift", o.time_offset_b_drift);
  if (std::abs(o.time_offset_b_drift) > 1e-3) {
    fail("time_offset_b_drift", "must be within +-1e-3 s/s (1000 ppm), got " + num(o.time_offset_b_drift));
  }
  if (std::abs(o.time_offset_b) > 1.0 || std::abs(o.time_offset_b + o.time_offset_b_drift * o.duration) > 1.0) {
    fail("time_offset_b", "tau_b must stay within +-1 s over the run, got " + num(o.time_offset_b) +
                              " s at the start, " + num(o.time_offset_b + o.time_offset_b_drift * o.duration) +
                              " s at the end");
  }
  require_nonneg("table_ripple_amplitude", o.table_ripple_amplitude);
  if (o.table_ripple_amplitude > 1.0 * kDeg) {
    fail("table_ripple_amplitude", "must be <= 1 deg, got " + num(o.table_ripple_amplitude / kDeg) + " deg");
  }
  if (!std::isfinite(o.table_ripple_frequency) || o.table_ripple_frequency <= 0.0 || o.table_ripple_frequency > 500.0) {
    fail("table_ripple_frequency", "must be in (0, 500] Hz, got " + num(o.table_ripple_frequency));
  }
  if (o.quadrature_subintervals < 1 || o.quadrature_subintervals > 64) {
    fail("quadrature_subintervals", "must be in [1, 64], got " + std::to_string(o.quadrature_subintervals));
  }
}

std::string_view to_string(RigPreset preset) { return preset == RigPreset::kRealistic ? "realistic" : "paper"; }

std::optional<RigPreset> rig_preset_from_string(std::string_view name) {
  if (name == "paper") return RigPreset::kPaper;
  if (name == "realistic") return RigPreset::kRealistic;
  return std::nullopt;
}

void apply_rig_preset(SimOptions& o, RigPreset preset) {
  const bool real = preset == RigPreset::kRealistic;
  o.gyro_g_sensitivity_sigma = real ? 0.05 * kDpsPerG : 0.0;
  o.gyro_g_sensitivity_a.reset();
  o.gyro_g_sensitivity_b.reset();
  o.time_offset_b = real ? 2e-3 : 0.0;
  o.time_offset_b_drift = 0.0;
  o.table_ripple_amplitude = real ? 0.01 * kDeg : 0.0;
  o.table_ripple_frequency = 40.0;
}

void RigErrorSettings::apply(SimOptions& o) const {
  apply_rig_preset(o, preset);
  if (g_sensitivity_dpsg) o.gyro_g_sensitivity_sigma = *g_sensitivity_dpsg * kDpsPerG;
  if (time_offset_b_ms) o.time_offset_b = *time_offset_b_ms * 1e-3;
  if (time_offset_b_drift_ppm) o.time_offset_b_drift = *time_offset_b_drift_ppm * 1e-6;
  if (table_ripple_deg) o.table_ripple_amplitude = *table_ripple_deg * kDeg;
  if (table_ripple_hz) o.table_ripple_frequency = *table_ripple_hz;
}

}  // namespace twinspin::sim
