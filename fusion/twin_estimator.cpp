#include "fusion/twin_estimator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "fusion/earth.h"
#include "fusion/filter_readings.h"
#include "fusion/magnetometer_heading.h"

namespace twinspin {

using namespace state;

namespace {

// A sample whose IMU values are not finite is treated as flagged invalid; the encoder
// readings are corrected by their calibration tables, the gyros by their temperature model.
SyncedSample sanitised(const SyncedSample& s, const EstimatorOptions& o) {
  SyncedSample c = s;
  c.enc_a = o.encoder_a.correct(s.enc_a);
  c.enc_b = o.encoder_b.correct(s.enc_b);
  if (std::isfinite(s.temp_a)) c.gyro_a -= (s.temp_a - o.temp_ref) * o.gyro_temp_coeff_a;
  if (std::isfinite(s.temp_b)) c.gyro_b -= (s.temp_b - o.temp_ref) * o.gyro_temp_coeff_b;
  c.valid_a = s.valid_a && s.gyro_a.allFinite() && s.acc_a.allFinite();
  c.valid_b = s.valid_b && s.gyro_b.allFinite() && s.acc_b.allFinite();
  return c;
}

// What the alignment takes from the estimator's options.
AlignmentSettings alignment_settings(const EstimatorOptions& o) {
  return AlignmentSettings{.when = o.alignment,
                           .level_duration = o.level_duration,
                           .level_tilt_sigma = o.level_tilt_sigma,
                           .align_accelerometers = o.align_accelerometers,
                           .accel_noise_100hz = o.accel_noise_100hz,
                           .heading = o.initial_heading,
                           .heading_sigma = o.initial_heading_sigma};
}

// The stillness test's noise densities from the estimator's noise options where not given.
StillnessOptions stillness_options(const EstimatorOptions& o) {
  StillnessOptions st = o.alignment.still;
  if (!(st.rate_density > 0.0)) {
    st.rate_density = std::max(o.filter.gyro_noise_density_a.maxCoeff(), o.filter.gyro_noise_density_b.maxCoeff());
  }
  // accel_noise_100hz is sigma per sample at 100 Hz: density = sigma / sqrt(100 Hz).
  if (!(st.force_density > 0.0)) st.force_density = o.accel_noise_100hz * std::sqrt(0.01);
  return st;
}

}  // namespace

TwinEstimator::TwinEstimator(const EstimatorOptions& options)
    : options_(options),
      bank_(options.filter, options.bank),
      attitude_(options.attitude),
      align_(alignment_settings(options), options.prior),
      still_(stillness_options(options)),
      gravity_(earth::normal_gravity(options.latitude, options.height)),
      gravity_update_(options.gravity, gravity_),
      earth_rate_update_(options.earth_rate, options.filter, options.latitude, gravity_) {}

bool TwinEstimator::process(const SyncedSample& sample, Estimate& out) {
  if (!place(sample)) return false;
  return update(out);
}

bool TwinEstimator::integrate(const SyncedSample& sample, AttitudeEstimate& early) {
  if (!place(sample)) return false;
  early = preview();
  return true;
}

bool TwinEstimator::place(const SyncedSample& sample) {
  if (placed_.pending) {
    Estimate skipped;  // integrate() twice: the previous sample's filter step is not lost
    update(skipped);
  }
  const SyncedSample s = sanitised(sample, options_);
  const bool have_prev = window_.size() > 0;
  const double dt = have_prev ? s.t - window_.newest().t : 0.0;
  if (have_prev && !(dt > 0.0)) {
    ++stats_.invalid_samples;  // time does not increase: the sample cannot be placed
    return false;
  }
  ++stats_.samples;
  if (!s.valid_a || !s.valid_b) ++stats_.invalid_samples;
  if (have_prev && !nominal_dt_known_) {
    // The filter's lag follows from the first interval (the nominal sample rate).
    lag_ = smoothing_lag(options_.smoothing_half_window, dt);
    nominal_dt_known_ = true;
    nominal_dt_ = dt;
    align_.set_sample_interval(dt);
  }
  // After a gap the sample starts afresh (its readings cover its own nominal interval,
  // not the gap): no interval to integrate or difference.
  const bool gap = have_prev && dt > kGapIntervals * nominal_dt_;
  if (gap) begin_gap(s, dt);
  placed_ = Placed{true, have_prev, gap, have_prev && !gap, dt};
  window_.push(s);
  if (placed_.interval) advance_head(s, dt);
  return true;
}

TwinEstimator::SampleRates TwinEstimator::sample_rates(const SyncedSample& s) const {
  SampleRates r;
  const Eigen::Vector2d inc = increments_.size() > 0 ? increments_.newest() : Eigen::Vector2d::Zero();
  r.phi_mid = head_phi_ - 0.5 * inc;
  // The sample after a gap has readings of its own nominal interval (begin_gap coasted
  // over the rest): its body rate with the model's table rates at its encoder angles.
  r.dt_own = placed_.gap ? nominal_dt_ : placed_.dt;
  r.rated = placed_.interval || (placed_.gap && s.valid_a && s.valid_b && filter_started_);
  r.phi_rate = !placed_.gap ? Eigen::Vector2d(inc / r.dt_own)
               : r.rated    ? bank_.table_rates(head_phi_(0), head_phi_(1),
                                                raw_readings(s, align_.accel_bias_a(), align_.accel_bias_b()))
                            : Eigen::Vector2d::Zero();
  r.f_ib_b = body_specific_force(s, r.phi_mid);
  r.omega_ib_b = r.rated ? body_rate(s, r.phi_mid, r.phi_rate, r.f_ib_b) : last_omega_;
  return r;
}

AttitudeEstimate TwinEstimator::preview() const {
  // The attitude integrator's step of update(), on a copy, with the corrections as they
  // stand before this sample's filter step.
  const SyncedSample& s = window_.newest();
  const SampleRates r = sample_rates(s);
  AttitudeEstimate a;
  a.t = s.t;
  if (align_.aligning()) {
    a.mode = Mode::kAlignment;
    attitude_output(attitude_.q_b_n(), a);
  } else {
    AttitudeIntegrator next = attitude_;
    if (placed_.have_prev) next.step(r.omega_ib_b, r.f_ib_b, r.dt_own);
    a.mode = gnss_.aided ? Mode::kGnssAided : Mode::kAutonomous;
    attitude_output(next.q_b_n(), a);
  }
  a.omega_nb_b = omega_nb_b(r.omega_ib_b, a.mode == Mode::kAlignment ? attitude_.q_b_n() : a.q_b_n);
  a.omega_ib_b = r.omega_ib_b;
  a.f_ib_b = r.f_ib_b;
  return a;
}

void TwinEstimator::attitude_output(const Quat& q_b_n, AttitudeEstimate& a) const {
  if (a.mode == Mode::kAlignment) {
    // Still levelling: the attitude levelled from the mean so far, with the prior sigmas.
    a.euler = align_.levelled_attitude();
    a.q_b_n = q_b_n_from_euler(a.euler);
    a.sigma_euler = align_.levelled_sigma();
  } else {
    a.q_b_n = q_b_n;
    a.euler = euler_from_C_b_n(q_b_n.toRotationMatrix());
    a.sigma_euler = attitude_sigma(a.euler.heading);
  }
}

bool TwinEstimator::update(Estimate& out) {
  if (!placed_.pending) return false;
  placed_.pending = false;
  const SyncedSample& s = window_.newest();
  run_filter();

  out = Estimate{};
  out.t = s.t;
  out.x = bank_.model_state();
  out.x(kPhiA) = head_phi_(0);
  out.x(kPhiB) = head_phi_(1);
  // The filter sees readings without the temperature model's part of the bias; the
  // estimate reports the whole gyro bias (MODEL.md §5's eps).
  if (std::isfinite(s.temp_a)) out.x.segment<3>(kEpsA) += (s.temp_a - options_.temp_ref) * options_.gyro_temp_coeff_a;
  if (std::isfinite(s.temp_b)) out.x.segment<3>(kEpsB) += (s.temp_b - options_.temp_ref) * options_.gyro_temp_coeff_b;
  out.sigma = bank_.variance().head<kN>().cwiseMax(0.0).cwiseSqrt();
  bank_.fill(out);

  AttitudeTrace trace;
  const SampleRates r = sample_rates(s);
  omega_ib_b_ = r.omega_ib_b;
  f_ib_b_ = r.f_ib_b;
  if (r.rated) update_stillness(s, r.omega_ib_b, r.f_ib_b, r.phi_rate, r.dt_own);
  if (align_.aligning()) {
    if (align_.add(s, body_specific_force(s, head_phi_), r.phi_mid, placed_.interval, stillness_, delta_prior())) {
      start_attitude();
    }
    out.mode = Mode::kAlignment;
  } else {
    trace = integrate_attitude(s, r);
    out.mode = gnss_.aided ? Mode::kGnssAided : Mode::kAutonomous;
  }
  const Quat q_b_n = attitude_.q_b_n();
  trace.C_b_n = q_b_n.toRotationMatrix();
  if (align_.aligning()) {
    // The attitude the alignment's Earth-rate updates refer to (align_earth_rate).
    trace.C_b_n = q_b_n_from_euler(align_.levelled_attitude()).toRotationMatrix();
    trace.levelled_tilt_variance = align_.levelled_tilt_variance();
  }
  trace_.push(trace);
  AttitudeEstimate a;
  a.mode = out.mode;
  attitude_output(q_b_n, a);
  out.q_b_n = a.q_b_n;
  out.euler = a.euler;
  out.sigma_euler = a.sigma_euler;
  return true;
}

TwinEstimator::AttitudeTrace TwinEstimator::integrate_attitude(const SyncedSample& s, const SampleRates& r) {
  last_omega_ = r.omega_ib_b;
  if (placed_.have_prev) attitude_.step(r.omega_ib_b, r.f_ib_b, r.dt_own);
  if (placed_.have_prev && (s.valid_a || s.valid_b)) {
    // The accelerometer noise per sample at this rate, averaged over the valid IMUs.
    const double sigma = options_.accel_noise_100hz * std::sqrt(0.01 / r.dt_own);
    gravity_update_.add(attitude_.q_b_n() * r.f_ib_b, omega_nb_b(r.omega_ib_b, attitude_.q_b_n()), r.dt_own,
                        sigma * sigma / (s.valid_a && s.valid_b ? 2.0 : 1.0));
  }
  AttitudeTrace trace;
  trace.active = s.valid_a && s.valid_b;
  trace.one_imu = s.valid_a != s.valid_b;
  trace.omega = r.omega_ib_b;
  trace.f_n = attitude_.q_b_n() * r.f_ib_b;
  trace.v_n = attitude_.v_n();
  return trace;
}

void TwinEstimator::begin_gap(const SyncedSample& s, double dt) {
  ++stats_.gaps;
  stats_.gap_time += dt - nominal_dt_;
  if (!align_.aligning()) coast_attitude(dt - nominal_dt_);  // (the sample's own interval follows)
  // The integrated velocity went unobserved: the aiding ends (the next two fixes that
  // agree start it again), and fixes from inside the gap have no velocity to meet.
  if (gnss_.aided) stop_aiding();
  gnss_candidate_ = false;
  while (gnss_pending_.size() > 0 && gnss_pending_[0].t <= s.t) {
    gnss_pending_.pop_oldest();
    ++stats_.gnss_dropped;
  }
  // Nothing is differenced or smoothed across the gap: the windows start again at s (the
  // samples before it the filter had not reached yet are skipped), the table angles come
  // from the encoders, and the filter restarts its angles when it steps again.
  window_.clear();
  increments_.clear();
  trace_.clear();
  if (std::isfinite(s.enc_a)) head_phi_(0) = s.enc_a;
  if (std::isfinite(s.enc_b)) head_phi_(1) = s.enc_b;
  head_from_encoders_ = false;
  filter_restart_ = filter_started_;
  // A gap is not motion: the stillness test starts a new window; the tilt update starts
  // a new interval.
  still_.reset();
  gravity_update_.reset_interval();
  stillness_ = Stillness{};
}

void TwinEstimator::coast_attitude(double dt) {
  // docs/filter.md, "A gap in the samples" (MODEL.md §6 without readings). A still vehicle
  // (the stillness window before the gap) keeps its attitude in n; a moving one turns on
  // at its mean body rate of the last max(lag, 10) samples. The error of that assumption per axis:
  // sigma_rate dt, with sigma_rate the smallest steady rate the stillness window would
  // miss (margin x the rate noise density / sqrt(window)) when still, else the body rate's
  // RMS over the window (how fast the vehicle turned; it may turn as fast the other way).
  // Before the stillness window is full again after a gap, nothing new is known: the
  // previous gap's assumption stands. The next full window checks it (update_stillness).
  if (stillness_.window_full) {
    gap_still_ = stillness_.still;
    gap_sigma_rate_ = gap_rate_sigma(stillness_);
  }
  const double sigma_rate = gap_sigma_rate_;
  gap_t2_ += dt * dt;
  Vec3 omega_nb_b = Vec3::Zero();
  if (!gap_still_) {
    const std::size_t n = std::min(trace_.size(), std::max<std::size_t>(lag_, 10));
    Vec3 sum = Vec3::Zero();
    int used = 0;
    for (std::size_t i = trace_.size() - n; i < trace_.size(); ++i) {
      if (!trace_[i].active) continue;
      sum += trace_[i].omega;
      ++used;
    }
    const Vec3 omega_ie_b = attitude_.q_b_n().conjugate() * earth::omega_ie_n(attitude_.lat());
    if (used > 0) omega_nb_b = sum / used - omega_ie_b;
  }
  attitude_.coast(omega_nb_b, dt);
  // Also the readings the attitude integrated but the filter will not see (lag samples on
  // each side of the gap): their white noise, 2 density^2 per axis and second at most.
  const double density =
      std::max(options_.filter.gyro_noise_density_a.maxCoeff(), options_.filter.gyro_noise_density_b.maxCoeff());
  const double unfiltered = 2.0 * static_cast<double>(lag_) * nominal_dt_;
  const double psi_sigma = std::min(sigma_rate * dt, kMaxGapAttitudeSigma);
  const double q = psi_sigma * psi_sigma + 2.0 * density * density * unfiltered;
  bank_.inflate_attitude(q * Mat3::Identity());
}

double TwinEstimator::gap_rate_sigma(const Stillness& verdict) const {
  const StillnessOptions st = stillness_options(options_);
  const double floor = st.margin * st.rate_density / std::sqrt(st.window);
  return verdict.window_full && verdict.still ? floor : std::max(floor, verdict.rate_rms);
}

void TwinEstimator::update_stillness(const SyncedSample& s, const Vec3& omega_ib_b, const Vec3& f_ib_b,
                                     const Eigen::Vector2d& phi_rate, double dt) {
  // MODEL.md §8: alignment and encoder calibration need a still vehicle. The test runs on
  // the body rate and specific force, so the tables' own turning is not motion. Until
  // the filters know the misalignments, the body rate carries each table's rate times
  // its IMU's misalignment error (Table 1: 1 deg x 28 deg/s = 0.5 deg/s); that much is
  // not motion either.
  if (!s.valid_a && !s.valid_b) return;
  const FilterVec& var = bank_.variance();
  const double leak = std::abs(phi_rate(0)) * std::sqrt(std::max(0.0, var.segment<9>(kCA).maxCoeff())) +
                      std::abs(phi_rate(1)) * (std::sqrt(std::max(0.0, var.segment<9>(kCB).maxCoeff())) +
                                               std::sqrt(std::max(0.0, var(kDelta))));
  stillness_ = still_.add(dt, omega_ib_b, f_ib_b, gravity_, leak);
  if (gap_t2_ > 0.0) {
    // After gaps: a vehicle that moves now may have started during them; what it turns
    // now beyond the rate sigma they assumed goes into psi, as soon as the motion is
    // evident (RMS rate above the still limit, even over a partial window) and at
    // the latest when the window is full.
    const bool evident = stillness_.rate_rms > options_.alignment.still.margin * stillness_.rate_sigma;
    if (stillness_.window_full || evident) {
      const double after = gap_rate_sigma(stillness_);
      if (!align_.aligning() && after > gap_sigma_rate_) {
        const double q = (after * after - gap_sigma_rate_ * gap_sigma_rate_) * gap_t2_;
        bank_.inflate_attitude(std::min(q, kMaxGapAttitudeSigma * kMaxGapAttitudeSigma) * Mat3::Identity());
        gap_sigma_rate_ = after;
      }
      if (stillness_.window_full) gap_t2_ = 0.0;
    }
  }
}

DeltaPrior TwinEstimator::delta_prior() const {
  return DeltaPrior{bank_.x()(kDelta), std::sqrt(std::max(0.0, bank_.variance()(kDelta)))};
}

AlignmentProgress TwinEstimator::alignment() const {
  return align_.progress(stillness_, window_.size() > 0 ? window_.newest().t : 0.0, delta_prior());
}

AlignmentVerdict TwinEstimator::finish_alignment() {
  const AlignmentVerdict v = align_.may_finish(stillness_);
  if (v.finished) start_attitude();
  return v;
}

bool TwinEstimator::realign(std::optional<double> heading, double heading_sigma) {
  if (stillness_.window_full && !stillness_.still) return false;
  align_psi_ = false;  // the psi states start again with the new alignment's attitude
  if (!heading && !align_.aligning()) {
    // Without a heading: the current one and its sigma.
    heading = euler_from_C_b_n(attitude_.q_b_n().toRotationMatrix()).heading;
    heading_sigma = std::sqrt(std::max(0.0, bank_.psi_covariance()(2, 2)));
  }
  align_.restart(heading, heading_sigma);
  if (gnss_.aided) stop_aiding();  // the attitude and its velocity start again
  return true;
}

bool TwinEstimator::set_heading(double heading, double heading_sigma) {
  if (!align_.set_heading(heading, heading_sigma)) return false;
  align_psi_ = false;  // the psi states start again with the new heading and its sigma
  return true;
}

bool TwinEstimator::magnetometer(const Vec3& m_b, double declination, double heading_sigma) {
  if (!align_.aligning()) return false;
  const Euler tilt = align_.levelled_attitude();
  const double h = heading_from_magnetometer(m_b, tilt.pitch, tilt.roll, declination);
  return std::isfinite(h) && set_heading(h, heading_sigma);
}

void TwinEstimator::set_encoder_corrections(const EncoderCorrection& a, const EncoderCorrection& b) {
  // The readings move by the old table's error minus the new one's; so do the filters'
  // angles, the head and the samples in the window (all first order in the error).
  auto shift = [&](double phi_a, double phi_b) {
    return Eigen::Vector2d(options_.encoder_a.error(phi_a) - a.error(phi_a),
                           options_.encoder_b.error(phi_b) - b.error(phi_b));
  };
  if (filter_started_) bank_.shift_table_angles(shift(bank_.x()(kPhiA), bank_.x()(kPhiB)));
  head_phi_ += shift(head_phi_(0), head_phi_(1));
  for (std::size_t i = 0; i < window_.size(); ++i) {
    SyncedSample& w = window_[i];
    const Eigen::Vector2d d = shift(w.enc_a, w.enc_b);
    w.enc_a += d(0);
    w.enc_b += d(1);
  }
  options_.encoder_a = a;
  options_.encoder_b = b;
}

ErrorPrior TwinEstimator::learned() const {
  ErrorPrior p;
  p.x = bank_.model_state();
  p.P = bank_.covariance().topLeftCorner<kN, kN>();
  const ThetaPosterior th = bank_.theta_estimate();
  p.theta = th.theta;
  p.sigma_theta = th.sigma_theta;
  p.accel_bias_a = align_.accel_bias_a();
  p.accel_bias_b = align_.accel_bias_b();
  return p;
}

void TwinEstimator::start_attitude() {
  const AlignedAttitude a = align_.finish(delta_prior());
  const Quat q_b_n = q_b_n_from_euler(a.attitude);
  attitude_.init(q_b_n, options_.latitude, options_.height);
  gravity_update_.restart();
  const bool learnt = align_psi_ && earth_rate_update_.counts().used > align_psi_used_;
  align_psi_ = false;
  if (!learnt) {
    bank_.start_attitude(Eigen::Vector3d(a.tilt_variance, a.tilt_variance, a.heading_variance).asDiagonal());
    return;
  }
  // The alignment's Earth-rate updates estimated psi of the levelled attitude with the
  // given heading; the tilt the alignment ends with (the accelerometer fit, when better
  // than the mean) is a measurement of psi's tilt part that leaves its variance there (as
  // the gravity update's floor, gravity_updater.cpp); then psi^ — mostly what the Earth
  // rate found of the heading — goes into the attitude.
  for (int i = 0; i < 2; ++i) {
    const double p = bank_.psi_covariance()(i, i), f2 = a.tilt_variance;
    if (!(p > f2)) continue;
    FilterRow H = FilterRow::Zero();
    H(kPsi + i) = 1.0;
    const std::array<FilterRow, 1> rows = {H};
    const std::array<double, 1> nu = {-bank_.x()(kPsi + i)};
    bank_.update_scalars(rows, nu, p * f2 / (p - f2), std::numeric_limits<double>::infinity());
  }
  correct_attitude();
}

Euler TwinEstimator::attitude_sigma(double h) const {
  // psi is a small rotation in n: heading error = -psi_U; pitch and roll from the
  // horizontal part resolved along the heading (exact only at small pitch and roll).
  const Eigen::Matrix3d& P = bank_.psi_covariance();
  const Eigen::Vector2d fwd(std::sin(h), std::cos(h)), right(std::cos(h), -std::sin(h));
  const Eigen::Matrix2d Ph = P.topLeftCorner<2, 2>();
  Euler sig;
  sig.heading = std::sqrt(std::max(0.0, P(2, 2)));
  sig.pitch = std::sqrt(std::max(0.0, right.dot(Ph * right)));
  sig.roll = std::sqrt(std::max(0.0, fwd.dot(Ph * fwd)));
  return sig;
}

Vec3 TwinEstimator::omega_nb_b() const { return omega_nb_b(omega_ib_b_, attitude_.q_b_n()); }

Vec3 TwinEstimator::omega_nb_b(const Vec3& omega_ib_b, const Quat& q_b_n) const {
  // omega_nb_b = omega_ib_b - C_n_b omega_ie_n (MODEL.md §2; omega_en_n neglected)
  return omega_ib_b - q_b_n.conjugate() * earth::omega_ie_n(options_.latitude);
}

void TwinEstimator::advance_head(const SyncedSample& s, double dt) {
  // Table angles at the newest sample: midpoint rule with the newest error estimate and
  // raw readings (MODEL.md §5 eq. (5)); encoder differences when a gyro row is missing.
  const SyncedSample& prev = window_[window_.size() - 2];
  Eigen::Vector2d inc;
  head_from_encoders_ = false;
  if (s.valid_a && s.valid_b && filter_started_) {
    const RateReadings j = raw_readings(s, align_.accel_bias_a(), align_.accel_bias_b());
    const Eigen::Vector2d f0 = bank_.table_rates(head_phi_(0), head_phi_(1), j);
    const Eigen::Vector2d mid = head_phi_ + 0.5 * dt * f0;
    inc = dt * bank_.table_rates(mid(0), mid(1), j);
  } else {
    // A gyro row is missing: the table angles come from the encoders alone, smoothed by a
    // quadratic fit over the last 2L + 1 samples (raw encoder noise times the table rate
    // would otherwise rotate the remaining IMU's axes by ~1e-3 rad).
    const std::size_t n = window_.size();
    const std::size_t span = std::max<std::size_t>(2 * lag_, 8);
    const EncoderFit fit = fit_encoders(window_, n > span + 1 ? n - 1 - span : 0, n - 1, s.t, prev.t);
    if (fit.ok) {
      // The increment from the angle used at the previous sample to the fit's angle now,
      // not the fit's own slope: the increments then add up to the encoder angle (a
      // slope estimate's error would accumulate in the attitude, ~0.1 deg in 10 s).
      inc = fit.now - head_phi_;
    } else {
      inc = Eigen::Vector2d(wrap_pi(s.enc_a - prev.enc_a), wrap_pi(s.enc_b - prev.enc_b));
    }
    head_from_encoders_ = true;
  }
  increments_.push(inc);
  head_phi_ += inc;
}

void TwinEstimator::run_filter() {
  const std::size_t n = window_.size();
  if (n < 2 * lag_ + 2) {
    if (!filter_started_) head_phi_ = Eigen::Vector2d(window_.newest().enc_a, window_.newest().enc_b);
    return;
  }
  const std::size_t center = n - 1 - lag_;
  const SyncedSample& c = window_[center];
  const SyncedSample& p = window_[center - 1];
  if (!filter_started_) {
    bank_.reset(p.enc_a, p.enc_b);
    if (options_.prior) bank_.start_from(*options_.prior);
    filter_started_ = true;
  } else if (filter_restart_) {
    // The first step after a gap: the filter did not see the time since its last step.
    bank_.restart_table_angles(p.t - filter_t_, p.enc_a, p.enc_b);
    filter_restart_ = false;
  }
  const FilterInput in = filter_input(center);
  const BankReport rep = bank_.step(in);
  filter_t_ = c.t;
  last_report_ = rep.best;
  use_gnss(c.t, center);
  if (align_.aligning()) {
    align_earth_rate(in, center);
  } else {
    if (stillness_.still && in.attitude_active && in.gyro_valid) earth_rate_update_.update(bank_, in);
    if (gravity_update_.due()) {
      const AccelAlignment& fit = align_.fit();
      gravity_update_.update(bank_, stillness_.still,
                             fit.ok ? accel_bias_sigma(fit) / gravity_ : options_.level_tilt_sigma);
    }
    correct_attitude();
  }
  ++stats_.filter_steps;
  stats_.bank_outliers += rep.outlier ? 1 : 0;
  stats_.bank_resets = bank_.resets();
  if (in.gyro_valid) {
    ++stats_.pseudo_updates;
    stats_.nis_sum += last_report_.pseudo_innovation * last_report_.pseudo_innovation / last_report_.pseudo_variance;
  }
  // Head = the filter's angles at the centre carried forward by the newer increments
  // (while a gyro row is missing the encoder fit of advance_head stands).
  if (head_from_encoders_) return;
  head_phi_ = Eigen::Vector2d(bank_.x()(kPhiA), bank_.x()(kPhiB));
  for (std::size_t i = increments_.size() - lag_; i < increments_.size(); ++i) head_phi_ += increments_[i];
}

EstimatorStats TwinEstimator::stats() const {
  // The updaters keep their own counters; they are read here, when asked.
  EstimatorStats st = stats_;
  const GravityUpdateCounts& g = gravity_update_.counts();
  st.gravity_used = g.used;
  st.gravity_skipped = g.skipped;
  st.gravity_rejected = g.rejected;
  st.gravity_recovered = g.recovered;
  st.earth_rate_used = earth_rate_update_.counts().used;
  st.earth_rate_rejected = earth_rate_update_.counts().rejected;
  return st;
}

FilterInput TwinEstimator::filter_input(std::size_t center) const {
  // (center = the newest sample less lag_: the fit has its lag_ samples after the centre.)
  FilterInput in = filter_readings(window_, center, lag_, align_.accel_bias_a(), align_.accel_bias_b());
  const AttitudeTrace& tr = trace_[center];
  // With one IMU left the attitude runs on it, and so does psi (build_single_imu_model).
  in.attitude_active = (tr.active && in.gyro_valid) || (tr.one_imu && in.imu_left != FilterInput::ImuLeft::kNone);
  in.C_b_n = tr.C_b_n;
  in.omega_used = tr.omega;
  if (gnss_.aided) velocity_input(in, center);
  return in;
}

void TwinEstimator::align_earth_rate(const FilterInput& in, std::size_t center) {
  // MODEL.md §11: the Earth rate is a reference whenever the vehicle is still, also while
  // it levels. The psi states then are the error of the levelled attitude with the given
  // heading (the attitude is not integrated: psi stays constant between updates); they
  // start at the first update with the levelling's tilt variance and the heading's.
  const double tilt_var = trace_[center].levelled_tilt_variance;
  if (!earth_rate_update_.enabled() || !stillness_.still || !in.gyro_valid || !(tilt_var > 0.0)) return;
  if (!align_psi_) {
    const double head_var = align_.heading_sigma() * align_.heading_sigma();
    bank_.start_attitude(Eigen::Vector3d(tilt_var, tilt_var, head_var).asDiagonal());
    align_psi_ = true;
    align_psi_used_ = earth_rate_update_.counts().used;
  }
  // (The levelled attitude changes as its mean takes in new samples: new accelerometer
  // data, not a known rotation, so psi^ stays the error estimate of the current one.)
  earth_rate_update_.update(bank_, in);
}

void TwinEstimator::correct_attitude() {
  const Vec3 psi_hat = bank_.x().segment<3>(kPsi);
  attitude_.correct(psi_hat);
  bank_.remove_attitude_error(psi_hat);
  gravity_update_.correct(psi_hat);
}

Vec3 TwinEstimator::body_rate(const SyncedSample& s, const Eigen::Vector2d& phi_mid, const Eigen::Vector2d& phi_rate,
                              const Vec3& f_ib_b) const {
  if (s.valid_a && s.valid_b)
    return bank_.body_rate(phi_mid(0), phi_mid(1), raw_readings(s, align_.accel_bias_a(), align_.accel_bias_b()));
  if (!s.valid_a && !s.valid_b) return last_omega_;
  // One IMU left (MODEL.md §6): its corrected rate in body axes minus the table rate,
  // here from the encoder fit; the missing IMU's values are not used. The g-sensitivity
  // terms (MODEL.md §11) take the body-frame specific force as the mean of both IMUs'
  // accelerometers (rate_model.cpp, common_force): the IMU that is left gives it alone,
  // seen in both IMUs' frames (a zero for the missing one would halve G f).
  const StateVec x = bank_.model_state();
  RateReadings j = raw_readings(s, align_.accel_bias_a(), align_.accel_bias_b());
  j.accel_a_f = C_b_pA(phi_mid(0)) * f_ib_b;
  j.accel_b_f = C_b_pB(phi_mid(1), x(kDelta)) * f_ib_b;
  if (s.valid_b && placed_.interval) {
    // IMU B alone: its reading is tau late (MODEL.md §11), e_B = eps_B + tau dJ_B/dt. With
    // both IMUs the psi states take up the tau^ dJ_B/dt the newest sample leaves out (the
    // filter's rates at the smoothed readings); without the filter's step nothing does, so
    // the difference of B's readings gives it: summed, tau^ (J_B(end) - J_B(start)).
    const SyncedSample& prev = window_[window_.size() - 2];
    if (prev.valid_b) j.gyro_b_dot_f = (s.gyro_b - prev.gyro_b) / placed_.dt;
  }
  return single_imu_body_rate(x, phi_mid(0), phi_mid(1), j, s.valid_a, s.valid_a ? phi_rate(0) : phi_rate(1));
}

Vec3 TwinEstimator::body_specific_force(const SyncedSample& s, const Eigen::Vector2d& phi) const {
  // MODEL.md §4: f_A = C_b_pA f_b, f_B = C_b_pB f_b; the mean of the valid IMUs.
  const double delta = bank_.x()(kDelta);
  Vec3 sum = Vec3::Zero();
  int n = 0;
  // The accelerometer biases of the alignment (zero until it succeeded).
  if (s.valid_a) {
    sum += C_b_pA(phi(0)).transpose() * (s.acc_a - align_.accel_bias_a());
    ++n;
  }
  if (s.valid_b) {
    sum += C_b_pB(phi(1), delta).transpose() * (s.acc_b - align_.accel_bias_b());
    ++n;
  }
  return n > 0 ? Vec3(sum / n) : Vec3::Zero();
}

}  // namespace twinspin
