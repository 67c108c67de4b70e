#include "sensors/sim/rig_simulator.h"

#include <algorithm>
#include <cmath>
#include <numbers>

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

  // MODEL.md §11 errors: their own stream, so the draws above are as without them.
  NormalStream g_draws(options_.seed, NoiseSource::kGSensitivity);
  for (Mat3* g : {&g_a_, &g_b_}) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) (*g)(r, c) = options_.gyro_g_sensitivity_sigma * g_draws.normal();
  }
  if (options_.gyro_g_sensitivity_a) g_a_ = *options_.gyro_g_sensitivity_a;
  if (options_.gyro_g_sensitivity_b) g_b_ = *options_.gyro_g_sensitivity_b;
  g_on_ = options_.gyro_g_sensitivity_sigma > 0.0 || options_.gyro_g_sensitivity_a || options_.gyro_g_sensitivity_b;
  shifted_b_ = options_.time_offset_b != 0.0 || options_.time_offset_b_drift != 0.0;
  pieces_ = options_.quadrature_subintervals;
  if (options_.table_ripple_amplitude > 0.0) {
    // 2 pi f h <= 0.25 for the sub-interval length h (sim_options.h).
    const double w_dt = 2.0 * std::numbers::pi * options_.table_ripple_frequency / options_.rate_hz;
    pieces_ = std::max(pieces_, static_cast<int>(std::ceil(w_dt / 0.25)));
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
  if (g_on_) {
    constants_.gs_a = g_a_;
    constants_.gs_b = g_b_;
  }
  if (shifted_b_) {
    constants_.tau_b = options_.time_offset_b;
    constants_.tau_b_drift = options_.time_offset_b_drift;
  }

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
  offset_a_ = phi_a - a.angle(0.0) - ripple(a, 0.0, kRipplePhaseA);
  offset_b_ = phi_b - b.angle(0.0) - ripple(b, 0.0, kRipplePhaseB);
  law_start_ = t_next;
  stopped_total_ = 0.0;
  if (!tables_running_) stopped_at_ = t_next;
}

double RigSimulator::law_time(double t) const {
  return (tables_running_ ? t : stopped_at_) - law_start_ - stopped_total_;
}

double RigSimulator::ripple(const motor::ModulationLaw& law, double tl, double phase) const {
  if (options_.table_ripple_amplitude == 0.0 || law.kind == motor::ModulationLaw::Kind::kStopped) return 0.0;
  return options_.table_ripple_amplitude *
         std::sin(2.0 * std::numbers::pi * options_.table_ripple_frequency * tl + phase);
}

double RigSimulator::law_rate(const motor::ModulationLaw& law, double t) const {
  return tables_running_ ? law.rate_at(law_time(t)) : 0.0;
}

double RigSimulator::table_rate(const motor::ModulationLaw& law, double t, double ripple_phase) const {
  if (!tables_running_) return 0.0;
  const double tl = law_time(t);
  double rate = law.rate_at(tl);
  if (options_.table_ripple_amplitude != 0.0 && law.kind != motor::ModulationLaw::Kind::kStopped) {
    const double w = 2.0 * std::numbers::pi * options_.table_ripple_frequency;
    rate += options_.table_ripple_amplitude * w * std::cos(w * tl + ripple_phase);
  }
  return rate;
}

void RigSimulator::integrate_piece(double a, double b, unsigned parts, Means& acc) const {
  gauss3_integrate(a, b, pieces_, [&](double t, double w) {
    const BodyKinematics kin = body_kinematics(profile_->at(t), position_.at(t));
    if ((parts & kPartA) != 0u) {
      const double phi_a = angle_a(t);
      const Vec3 f_a = accel_a_reading(kin.f_ib_b, phi_a, Vec3::Zero());
      Vec3 j_a = gyro_a_reading(kin.omega_ib_b, phi_a, law_rate(law_a_, t), m_a_, Vec3::Zero());
      if (g_on_) j_a += g_a_ * f_a;  // MODEL.md §11: J_A += G_A f_A
      acc.omega_ib_b += w * kin.omega_ib_b;
      acc.f_ib_b += w * kin.f_ib_b;
      acc.gyro_a += w * j_a;
      acc.acc_a += w * f_a;
    }
    if ((parts & kPartB) != 0u) {
      const double phi_b = angle_b(t);
      const Vec3 f_b = accel_b_reading(kin.f_ib_b, phi_b, delta_, Vec3::Zero());
      Vec3 j_b = gyro_b_reading(kin.omega_ib_b, phi_b, law_rate(law_b_, t), delta_, m_b_, Vec3::Zero());
      if (g_on_) j_b += g_b_ * f_b;  // MODEL.md §11: J_B += G_B f_B
      acc.gyro_b += w * j_b;
      acc.acc_b += w * f_b;
    }
  });
}

void RigSimulator::integrate_interval(double a, double b, unsigned parts, Means& acc) const {
  auto bp = std::upper_bound(breakpoints_.begin(), breakpoints_.end(), a);
  for (; bp != breakpoints_.end() && *bp < b; ++bp) {
    integrate_piece(a, *bp, parts, acc);
    a = *bp;
  }
  integrate_piece(a, b, parts, acc);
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

  // Interval means of the noise-free readings, split at breakpoints inside (t0, t1);
  // IMU B's over its own interval when it has a time offset.
  Means acc;
  const double t0_b = shifted_b_ ? t0 + time_offset_b(t0) : t0;
  const double t1_b = shifted_b_ ? t1 + time_offset_b(t1) : t1;
  integrate_interval(t0, t1, shifted_b_ ? kPartA : kPartA | kPartB, acc);
  if (shifted_b_) integrate_interval(t0_b, t1_b, kPartB, acc);
  if (options_.table_ripple_amplitude > 0.0) {
    // The ripple's own rate term, integrated exactly: the table rate enters eq. (1) as
    // M C_b_pA [0, r, 0] = M [0, r, 0] (A turns about y_b) and M C~_b_pB C_delta C_delta^T
    // [r, 0, 0] = M [r, 0, 0] (B about x_b), so its integral is M times the ripple's change.
    // The rest of the integrand depends on the ripple only through the angle (smooth).
    auto ripple_at = [this](const motor::ModulationLaw& law, double t, double phase) {
      return ripple(law, law_time(t), phase);
    };
    acc.gyro_a += m_a_.col(1) * (ripple_at(law_a_, t1, kRipplePhaseA) - ripple_at(law_a_, t0, kRipplePhaseA));
    acc.gyro_b += m_b_.col(0) * (ripple_at(law_b_, t1_b, kRipplePhaseB) - ripple_at(law_b_, t0_b, kRipplePhaseB));
  }
  const double inv_dt = 1.0 / dt;
  const double inv_dt_b = shifted_b_ ? 1.0 / (t1_b - t0_b) : inv_dt;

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
  rates.t_begin_b = t0_b;
  rates.t_end_b = t1_b;
  rates.gyro_b_clean = acc.gyro_b * inv_dt_b + rates.bias_b_mean;
  rates.acc_a_clean = acc.acc_a * inv_dt + errors_a_.accel_bias;
  rates.acc_b_clean = acc.acc_b * inv_dt_b + errors_b_.accel_bias;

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
  rates.phi_a_dot = table_rate(law_a_, t1, kRipplePhaseA);
  rates.phi_b_dot = table_rate(law_b_, t1, kRipplePhaseB);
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
