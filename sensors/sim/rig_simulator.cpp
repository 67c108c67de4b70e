#include "sensors/sim/rig_simulator.h"

#include <cmath>

#include "fusion/truth_model.h"
#include "sensors/sim/quadrature.h"

namespace twinspin::sim {

struct RigSimulator::Means {
  Vec3 omega_ib_b = Vec3::Zero();
  Vec3 f_ib_b = Vec3::Zero();
  Vec3 gyro_a = Vec3::Zero();
  Vec3 gyro_b = Vec3::Zero();
  Vec3 acc_a = Vec3::Zero();
  Vec3 acc_b = Vec3::Zero();
};

namespace {

std::size_t row_count(const SimOptions& o) {
  // The small slack keeps 3600 s * 100 Hz at 360000 despite rounding of the product.
  return static_cast<std::size_t>(std::floor(o.duration * o.rate_hz + 1e-6));
}

const SimOptions& validated(const SimOptions& o) {
  validate(o);
  return o;
}

}  // namespace

RigSimulator::RigSimulator(const SimOptions& options)
    : options_(validated(options)),
      profile_(make_profile(options_.profile, options_.seed)),
      gyro_noise_a_(options_.seed, NoiseSource::kGyroNoiseA),
      gyro_noise_b_(options_.seed, NoiseSource::kGyroNoiseB),
      accel_noise_a_(options_.seed, NoiseSource::kAccelNoiseA),
      accel_noise_b_(options_.seed, NoiseSource::kAccelNoiseB),
      bias_walk_a_(options_.seed, NoiseSource::kBiasWalkA),
      bias_walk_b_(options_.seed, NoiseSource::kBiasWalkB),
      encoder_a_(options_.seed, NoiseSource::kEncoderA),
      encoder_b_(options_.seed, NoiseSource::kEncoderB),
      n_(row_count(options_)),
      position_(Position{options_.lat, options_.lon, options_.height}),
      law_a_(options_.table_a),
      law_b_(options_.table_b) {
  // Constant errors: always drawn in the same order, then overridden, so explicit values
  // or disabled errors leave the rest of the run's random numbers unchanged.
  NormalStream draws(options_.seed, NoiseSource::kErrorDraws);
  errors_a_ = draw_imu_errors(draws, options_.error_sigmas);
  errors_b_ = draw_imu_errors(draws, options_.error_sigmas);
  delta_ = options_.delta_sigma * draws.normal();
  if (options_.imu_a_errors) errors_a_ = *options_.imu_a_errors;
  if (options_.imu_b_errors) errors_b_ = *options_.imu_b_errors;
  if (options_.delta) delta_ = *options_.delta;

  const bool on = options_.errors_enabled;
  if (!on) {
    errors_a_ = ImuErrors{};
    errors_b_ = ImuErrors{};
    delta_ = 0.0;
  }
  const double noise_scale = on ? std::sqrt(options_.rate_hz / options_.noise_reference_rate_hz) : 0.0;
  sigma_gyro_a_ = noise_scale * options_.gyro_noise_a;
  sigma_gyro_b_ = noise_scale * options_.gyro_noise_b;
  sigma_acc_a_ = noise_scale * options_.accel_noise_a;
  sigma_acc_b_ = noise_scale * options_.accel_noise_b;
  theta_ = on ? options_.theta : 0.0;
  sigma_enc_ = on ? options_.encoder_noise : 0.0;
  resolution_ = on ? options_.encoder_resolution : 0.0;
  if (on) {
    harmonics_a_ = options_.encoder_harmonics_a;
    harmonics_b_ = options_.encoder_harmonics_b;
  }

  m_a_ = errors_a_.forward();
  m_b_ = errors_b_.forward();
  bias_a_ = errors_a_.gyro_bias0;
  bias_b_ = errors_b_.gyro_bias0;

  constants_.forward_a = m_a_;
  constants_.forward_b = m_b_;
  constants_.C_a = filter_C_from_forward(m_a_);
  constants_.C_b = filter_C_from_forward(m_b_);
  constants_.delta = delta_;
  constants_.acc_bias_a = errors_a_.accel_bias;
  constants_.acc_bias_b = errors_b_.accel_bias;
  constants_.theta = theta_;

  breakpoints_ = profile_->breakpoints(static_cast<double>(n_) / options_.rate_hz);
  v_prev_ = profile_->at(0.0).v_n;
}

RigSimulator::~RigSimulator() = default;

void RigSimulator::set_tables_running(bool running) {
  if (running == tables_running_) return;
  const double t_next = static_cast<double>(k_) / options_.rate_hz;  // start of the next row
  if (running) {
    stopped_total_ += t_next - stopped_at_;
  } else {
    stopped_at_ = t_next;
  }
  tables_running_ = running;
}

void RigSimulator::set_table_laws(const motor::ModulationLaw& a, const motor::ModulationLaw& b) {
  const double t_next = static_cast<double>(k_) / options_.rate_hz;  // start of the next row
  const double phi_a = angle_a(t_next), phi_b = angle_b(t_next);
  law_a_ = a;
  law_b_ = b;
  offset_a_ = phi_a - a.angle(0.0);
  offset_b_ = phi_b - b.angle(0.0);
  law_start_ = t_next;
  stopped_total_ = 0.0;
  if (!tables_running_) stopped_at_ = t_next;
}

double RigSimulator::law_time(double t) const {
  return (tables_running_ ? t : stopped_at_) - law_start_ - stopped_total_;
}

double RigSimulator::table_rate(const motor::ModulationLaw& law, double t) const {
  return tables_running_ ? law.rate_at(law_time(t)) : 0.0;
}

void RigSimulator::integrate_piece(double a, double b, Means& acc) const {
  gauss3_integrate(a, b, options_.quadrature_subintervals, [&](double t, double w) {
    const BodyKinematics kin = body_kinematics(profile_->at(t), position_.at(t));
    const double phi_a = angle_a(t);
    const double phi_b = angle_b(t);
    acc.omega_ib_b += w * kin.omega_ib_b;
    acc.f_ib_b += w * kin.f_ib_b;
    acc.gyro_a += w * gyro_a_reading(kin.omega_ib_b, phi_a, table_rate(law_a_, t), m_a_, Vec3::Zero());
    acc.gyro_b += w * gyro_b_reading(kin.omega_ib_b, phi_b, table_rate(law_b_, t), delta_, m_b_, Vec3::Zero());
    acc.acc_a += w * accel_a_reading(kin.f_ib_b, phi_a, Vec3::Zero());
    acc.acc_b += w * accel_b_reading(kin.f_ib_b, phi_b, delta_, Vec3::Zero());
  });
}

bool RigSimulator::next(SyncedSample& s, TruthRow& truth) {
  TruthRates rates;
  return next(s, truth, rates);
}

bool RigSimulator::next(SyncedSample& s, TruthRow& truth, TruthRates& rates) {
  if (k_ >= n_) return false;
  const double t0 = static_cast<double>(k_) / options_.rate_hz;
  const double t1 = static_cast<double>(k_ + 1) / options_.rate_hz;
  const double dt = t1 - t0;

  const MotionState m1 = profile_->at(t1);
  position_.advance(t0, t1, v_prev_, profile_->at(0.5 * (t0 + t1)).v_n, m1.v_n);

  // Interval means of the noise-free readings, split at breakpoints inside (t0, t1).
  Means acc;
  while (next_breakpoint_ < breakpoints_.size() && breakpoints_[next_breakpoint_] <= t0) ++next_breakpoint_;
  double a = t0;
  while (next_breakpoint_ < breakpoints_.size() && breakpoints_[next_breakpoint_] < t1) {
    integrate_piece(a, breakpoints_[next_breakpoint_], acc);
    a = breakpoints_[next_breakpoint_];
    ++next_breakpoint_;
  }
  integrate_piece(a, t1, acc);
  const double inv_dt = 1.0 / dt;

  // Bias random walk: step to t1, and the exact interval mean given both ends.
  const double theta = t0 >= options_.theta_step_time && options_.errors_enabled ? options_.theta_after_step : theta_;
  const double step_sigma = theta * std::sqrt(dt);
  const double bridge_sigma = theta * std::sqrt(dt / 12.0);
  auto walk = [&](NormalStream& rng, Vec3& bias, Vec3& mean) {
    for (int i = 0; i < 3; ++i) {
      const double n_step = rng.normal();
      const double n_bridge = rng.normal();
      const double b0 = bias[i];
      bias[i] = b0 + step_sigma * n_step;
      mean[i] = 0.5 * (b0 + bias[i]) + bridge_sigma * n_bridge;
    }
  };
  walk(bias_walk_a_, bias_a_, rates.bias_a_mean);
  walk(bias_walk_b_, bias_b_, rates.bias_b_mean);
  // Temperature ramp: the bias's thermal part k (T - T0), linear in t, so its interval
  // mean is its value at the midpoint.
  const double on_k = options_.errors_enabled ? 1.0 : 0.0;
  const double dT_mid = options_.temperature_rate * 0.5 * (t0 + t1), dT_end = options_.temperature_rate * t1;
  rates.bias_a_mean += on_k * dT_mid * options_.gyro_temp_coeff_a;
  rates.bias_b_mean += on_k * dT_mid * options_.gyro_temp_coeff_b;

  rates.t_begin = t0;
  rates.t_end = t1;
  rates.omega_ib_b_mean = acc.omega_ib_b * inv_dt;
  rates.f_ib_b_mean = acc.f_ib_b * inv_dt;
  rates.gyro_a_clean = acc.gyro_a * inv_dt + rates.bias_a_mean;
  rates.gyro_b_clean = acc.gyro_b * inv_dt + rates.bias_b_mean;
  rates.acc_a_clean = acc.acc_a * inv_dt + errors_a_.accel_bias;
  rates.acc_b_clean = acc.acc_b * inv_dt + errors_b_.accel_bias;

  const double phi_a = angle_a(t1);
  const double phi_b = angle_b(t1);

  s.t = t1;
  s.gyro_a = rates.gyro_a_clean + sigma_gyro_a_.cwiseProduct(gyro_noise_a_.normal3());
  s.gyro_b = rates.gyro_b_clean + sigma_gyro_b_.cwiseProduct(gyro_noise_b_.normal3());
  s.acc_a = rates.acc_a_clean + sigma_acc_a_.cwiseProduct(accel_noise_a_.normal3());
  s.acc_b = rates.acc_b_clean + sigma_acc_b_.cwiseProduct(accel_noise_b_.normal3());
  s.enc_a = encoder_reading(phi_a, harmonics_a_, sigma_enc_, encoder_a_.normal(), resolution_);
  s.enc_b = encoder_reading(phi_b, harmonics_b_, sigma_enc_, encoder_b_.normal(), resolution_);
  s.temp_a = options_.temperature + dT_end;
  s.temp_b = options_.temperature + dT_end;
  s.valid_a = true;
  s.valid_b = true;

  const BodyKinematics kin1 = body_kinematics(m1, position_.end());
  rates.omega_nb_b = kin1.omega_nb_b;
  rates.omega_ib_b = kin1.omega_ib_b;
  rates.f_ib_b = kin1.f_ib_b;
  rates.phi_a_dot = table_rate(law_a_, t1);
  rates.phi_b_dot = table_rate(law_b_, t1);
  rates.position = position_.end();

  truth.t = t1;
  truth.euler = m1.euler;
  truth.euler.heading = wrap_pi(m1.euler.heading);
  truth.q_b_n = q_b_n_from_euler(m1.euler);
  truth.phi_a = phi_a;
  truth.phi_b = phi_b;
  truth.bias_a = bias_a_ + on_k * dT_end * options_.gyro_temp_coeff_a;
  truth.bias_b = bias_b_ + on_k * dT_end * options_.gyro_temp_coeff_b;
  truth.v_n = m1.v_n;

  v_prev_ = m1.v_n;
  ++k_;
  return true;
}

}  // namespace twinspin::sim
