#include "daemon/fusion_core.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <fmt/format.h>

namespace twinspin::daemon {

namespace {
constexpr double kLostAfter_s = 0.1;    // no valid sample for this long: lost
constexpr double kDegradedFor_s = 1.0;  // an invalid sample within this long: degraded
/// True once per 1/hz of sample time: when t enters a new slot floor(t hz).
bool due(double t, double hz, std::int64_t& last_slot) {
  const auto slot = static_cast<std::int64_t>(std::floor(t * hz + 1e-6));
  if (slot <= last_slot) return false;
  last_slot = slot;
  return true;
}

std::uint8_t waiting_code(const AlignmentProgress& a) {
  if (!a.aligning) return twinspin_bus_ALIGN_NOT_ALIGNING;
  return bus::to_bus(a.waiting_for);
}

std::uint8_t calibration_code(CalibrationState s) {
  switch (s) {
    case CalibrationState::kIdle: return twinspin_bus_CALIBRATION_IDLE;
    case CalibrationState::kRunning: return twinspin_bus_CALIBRATION_RUNNING;
    case CalibrationState::kDone: return twinspin_bus_CALIBRATION_DONE;
    case CalibrationState::kFailed: return twinspin_bus_CALIBRATION_FAILED;
  }
  return twinspin_bus_CALIBRATION_IDLE;
}

std::uint8_t failure_code(CalibrationFailure f) {
  switch (f) {
    case CalibrationFailure::kNone: return twinspin_bus_CALIBRATION_NO_FAILURE;
    case CalibrationFailure::kVehicleMoved: return twinspin_bus_CALIBRATION_VEHICLE_MOVED;
    case CalibrationFailure::kRateNotReached: return twinspin_bus_CALIBRATION_RATE_NOT_REACHED;
    case CalibrationFailure::kRateLost: return twinspin_bus_CALIBRATION_RATE_LOST;
    case CalibrationFailure::kFitRefused: return twinspin_bus_CALIBRATION_FIT_REFUSED;
    case CalibrationFailure::kImuMissing: return twinspin_bus_CALIBRATION_IMU_MISSING;
    case CalibrationFailure::kCancelled: return twinspin_bus_CALIBRATION_CANCELLED;
  }
  return twinspin_bus_CALIBRATION_NO_FAILURE;
}

/// Largest |dphi0| of a correction table over a turn, rad.
double largest_correction(const EncoderCorrection& c) {
  if (c.size() == 0) return 0.0;
  double m = 0.0;
  constexpr int kSteps = 720;
  for (int i = 0; i < kSteps; ++i) m = std::max(m, std::abs(c.error(2.0 * std::numbers::pi * i / kSteps)));
  return m;
}

}  // namespace

ModeOptions mode_options(const DaemonConfig& c) {
  ModeOptions m;
  m.gnss_timeout_s = c.gnss_timeout_s;
  m.still_rate = c.still_rate_dps * kDeg;
  m.heading_sigma = c.estimator.initial_heading_sigma;
  m.calibration_duration_s = c.calibration.duration_s;
  m.calibration_rate = c.calibration.rate;
  return m;
}

CalibrationRunOptions calibration_options(const DaemonConfig& c) {
  CalibrationRunOptions o;
  o.fit.harmonics = c.calibration.harmonics;
  o.fit.trend_degree = c.calibration.trend_degree;
  o.rate_tolerance = c.calibration.rate_tolerance;
  return o;
}

FusionCore::FusionCore(const EstimatorOptions& estimator, const PublishConfig& publish, const ModeOptions& modes,
                       const CalibrationRunOptions& calibration, Outputs& out, TableLaws* tables)
    : publish_(publish),
      out_(out),
      tables_(tables),
      modes_(modes),
      estimator_(estimator),
      heading_sigma_(modes.heading_sigma),
      gnss_timeout_s_(modes.gnss_timeout_s),
      calibration_(calibration) {}

double FusionCore::mean_nis() const {
  const EstimatorStats& st = estimator_.stats();
  return st.pseudo_updates > 0 ? st.nis_sum / static_cast<double>(st.pseudo_updates) : 0.0;
}

void FusionCore::track(ImuTrack& imu, bool valid, double t) {
  ++imu.samples;
  if (valid) {
    imu.last_valid_t = t;
  } else {
    ++imu.invalid;
    imu.last_invalid_t = t;
  }
}

ImuView FusionCore::imu(char which) const {
  const ImuTrack& m = which == 'a' ? imu_a_ : imu_b_;
  ImuView v;
  v.samples = m.samples;
  v.invalid = m.invalid;
  if (m.samples == 0 || last_t_ - m.last_valid_t > kLostAfter_s) {
    v.state = twinspin_bus_DEVICE_LOST;
  } else if (last_t_ - m.last_invalid_t < kDegradedFor_s) {
    v.state = twinspin_bus_DEVICE_DEGRADED;
  } else {
    v.state = twinspin_bus_DEVICE_OK;
  }
  return v;
}

template <class F>
void FusionCore::emit(const char* what, F&& write) {
  try {
    write();
  } catch (const std::exception& e) {
    if (output_errors_++ % 1000 == 0) {
      out_.note(true, fmt::format("{} not published ({} output errors so far): {}", what, output_errors_, e.what()));
    }
  }
}

bool FusionCore::publish_first(const SyncedSample& s, std::int64_t stamp_ns, std::uint64_t seq) {
  ++samples_;
  if (samples_ > 1 && s.t > last_t_) sample_dt_ = s.t - last_t_;
  last_t_ = s.t;
  last_stamp_ns_ = stamp_ns;
  track(imu_a_, s.valid_a, s.t);
  track(imu_b_, s.valid_b, s.t);
  // Publish first: the attitude (and the ROS Imu) as soon as the sample is integrated, with
  // the corrections known before its filter step (TwinEstimator::integrate); the step follows.
  AttitudeEstimate early;
  const bool placed = estimator_.integrate(s, early);
  if (placed && due(s.t, publish_.attitude_hz, last_attitude_slot_))
    emit("attitude", [&] { out_.attitude(bus::to_attitude(early, stamp_ns, seq_attitude_++)); });
  if (placed && publish_.ros.enabled && due(s.t, publish_.ros.imu_hz, last_imu_slot_))
    emit("imu", [&] { out_.imu(imu_output(early, stamp_ns)); });
  if (publish_.samples) emit("sample", [&] { out_.sample(bus::to_sample(s, stamp_ns, seq)); });
  return placed;
}

void FusionCore::finish_sample(const SyncedSample& s, std::int64_t stamp_ns, bool placed) {
  if (!placed || !estimator_.update(estimate_)) return;
  // The raw readings (the estimator applies the tables in use to its own copy).
  if (calibration_.running() && calibration_.add(s, estimator_.stillness())) calibration_ended();

  omega_nb_b_ = estimator_.omega_nb_b();
  bool left_gnss = false;
  mode_ = modes_.update(estimate_.mode, clock_ns(), &left_gnss);
  if (left_gnss) {
    if (estimate_.mode == Mode::kGnssAided) end_gnss();  // the fixes stopped before the estimator's timeout
    out_.note(false, fmt::format("gnss_aided ended at t {:.1f} s: {}; autonomous", last_t_,
                                 gnss_.any && last_t_ - gnss_.last_t > gnss_timeout_s_
                                     ? "no GNSS fix"
                                     : "the estimator fell back (no fix passed its gates)"));
  }

  if (due(s.t, publish_.estimates_hz, last_estimates_slot_))
    emit("estimates", [&] { out_.estimates(bus::to_estimates(estimate_, mode_, stamp_ns, seq_estimates_++)); });
}

bus::ImuOutput FusionCore::imu_output(const AttitudeEstimate& a, std::int64_t stamp_ns) const {
  bus::ImuOutput m;
  m.t = a.t;
  m.stamp_ns = stamp_ns;
  m.q_b_n = a.q_b_n;
  m.sigma_euler = a.sigma_euler;
  m.omega_ib_b = a.omega_ib_b;
  m.f_ib_b = a.f_ib_b;
  // Per body axis, for the mean of the two IMUs (docs/ros.md): a quarter of the sum of
  // their residual gyro-bias variances (MODEL.md §5 eps_A, eps_B, averaged over the sensor
  // axes, which turn with the tables) and of their white-noise variances at the sample rate.
  const EstimatorOptions& o = estimator_.options();
  const double rate_hz = sample_dt_ > 0.0 ? 1.0 / sample_dt_ : 100.0;
  const double bias_var = (estimate_.sigma.segment<3>(state::kEpsA).squaredNorm() +
                           estimate_.sigma.segment<3>(state::kEpsB).squaredNorm()) /
                          3.0;
  const double noise_var =
      (o.filter.gyro_noise_density_a.squaredNorm() + o.filter.gyro_noise_density_b.squaredNorm()) / 3.0 * rate_hz;
  m.sigma_omega = 0.5 * std::sqrt(bias_var + noise_var);
  // Specific force, the mean of two IMUs: their accelerometer-bias sigma from the alignment
  // (before one, the filter's prior sigma of that mean) and their white noise (given at 100 Hz).
  const double fitted = estimator_.alignment().accel_bias_sigma;
  const double bias_f2 = fitted > 0.0 ? fitted * fitted / 2.0 : o.filter.accel_bias_sigma0 * o.filter.accel_bias_sigma0;
  const double noise_f2 = o.accel_noise_100hz * o.accel_noise_100hz * rate_hz / 100.0 / 2.0;
  m.sigma_f = std::sqrt(bias_f2 + noise_f2);
  return m;
}

void FusionCore::calibration_ended() {
  const CalibrationStatus& st = calibration_.status();
  if (tables_ != nullptr) tables_->modulate();
  if (st.state == CalibrationState::kDone) {
    const EncoderCorrection a(calibration_.result_a().harmonics), b(calibration_.result_b().harmonics);
    estimator_.set_encoder_corrections(a, b);
    out_.note(false, fmt::format("encoder calibration done at t {:.1f} s: residual RMS A {:.4f} deg, B {:.4f} deg; "
                                 "largest correction A {:.3f} deg, B {:.3f} deg; tables applied, modulation resumed",
                                 last_t_, st.residual_rms_a / kDeg, st.residual_rms_b / kDeg,
                                 largest_correction(a) / kDeg, largest_correction(b) / kDeg));
  } else {
    out_.note(true, fmt::format("encoder calibration failed at t {:.1f} s: {}{}{}; the old tables stay, modulation "
                                "resumed",
                                last_t_, to_string(st.failure), *calibration_.fit_reason() != '\0' ? ": " : "",
                                calibration_.fit_reason()));
  }
}

EstimatorView FusionCore::view() const {
  EstimatorView v;
  v.mode = estimate_.mode;
  v.body_rate = omega_nb_b_.norm();
  v.alignment = estimator_.alignment();
  // The stillness runs in every mode; alignment() reports it only while aligning.
  const Stillness& st = estimator_.stillness();
  v.alignment.still = st.still;
  v.alignment.still_known = st.window_full;
  v.alignment.rate_rms = st.rate_rms;
  v.calibrating = calibration_.running();
  v.calibration_progress = calibration_.status().progress;
  v.tables = tables_ != nullptr;
  return v;
}

void FusionCore::end_gnss() {
  estimator_.end_gnss();
  estimate_.mode = Mode::kAutonomous;
  mode_ = Mode::kAutonomous;
}

bool FusionCore::refuse(GnssVerdict v) {
  switch (v) {
    case GnssVerdict::kFuture: ++gnss_.future; break;
    case GnssVerdict::kStale: ++gnss_.stale; break;
    case GnssVerdict::kSpeed: ++gnss_.speed; break;
    default: ++gnss_.invalid; break;
  }
  return false;
}

bool FusionCore::gnss_fix(const twinspin_bus_GnssFix& f, std::int64_t now_ns) {
  if (const GnssVerdict v = check_stamp(f.stamp_ns, now_ns, gnss_limits_); v != GnssVerdict::kOk) {
    ++gnss_.received;
    return refuse(v);
  }
  GnssFix fix = from_bus(f);
  // No sample yet, or a virtual clock: the stamp cannot be placed on the samples' time (NaN).
  // The difference in double: any two int64 stamps (a hostile one too) without overflow.
  if (samples_ > 0 && time_scale_ > 0.0) {
    fix.t = last_t_ + (static_cast<double>(f.stamp_ns) - static_cast<double>(last_stamp_ns_)) * 1e-9 * time_scale_;
  }
  return gnss(fix);
}

bool FusionCore::gnss(const GnssFix& fix) {
  ++gnss_.received;
  if (const GnssVerdict v = check_fix(fix, gnss_limits_); v != GnssVerdict::kOk) return refuse(v);
  if (!std::isfinite(fix.t) || samples_ == 0 || std::abs(fix.t - last_t_) > kMaxGnssTimeOffset)
    return refuse(GnssVerdict::kInvalid);
  gnss_.any = true;
  gnss_.last_t = fix.t;
  if (publish_.samples) {
    // Its stamp from its sample time (the newest sample's stamp + the time since it).
    const std::int64_t stamp = last_stamp_ns_ + std::llround((fix.t - last_t_) * 1e9);
    emit("gnss", [&] { out_.gnss(bus::to_gnss_sample(fix, stamp, seq_fixes_++, gnss_source_)); });
  }
  modes_.gnss_fix(std::llround(fix.t * 1e9));
  if (!modes_.gnss_requested()) {
    ++gnss_.unused;
    return true;
  }
  estimator_.add_gnss(fix);  // counted there (EstimatorStats::gnss_*)
  return true;
}

CommandResult FusionCore::command(const CommandRequest& cmd) { return act(modes_.handle(cmd, view(), clock_ns())); }

CommandResult FusionCore::act(CommandResult r) {
  auto refuse = [&](std::string why) {
    r.accepted = false;
    r.reason = std::move(why);
    return r;
  };
  switch (r.action) {
    case Action::kNone: break;
    case Action::kRealign:
      if (!estimator_.realign(r.heading, heading_sigma_))
        return refuse("the vehicle is moving (stillness test): alignment needs it still");
      mode_ = Mode::kAlignment;
      estimate_.mode = Mode::kAlignment;
      return r;
    case Action::kFinishAlignment: {
      const AlignmentVerdict v = estimator_.finish_alignment();
      if (!v.finished) return refuse(fmt::format("alignment cannot finish: {}", v.reason));
      estimate_.mode = Mode::kAutonomous;
      break;
    }
    case Action::kCalibrateEncoders:
      calibration_.start(r.duration_s, r.table_rate);
      tables_->constant_rate(r.table_rate);
      return r;
    case Action::kCancelCalibration:
      if (calibration_.cancel()) calibration_ended();  // the old tables stay, modulation resumes
      return r;
    case Action::kEndGnss: end_gnss(); break;
  }
  if (r.accepted) mode_ = modes_.update(estimate_.mode, clock_ns());
  return r;
}

LearnedSnapshot FusionCore::snapshot() const {
  LearnedSnapshot s;
  s.prior = estimator_.learned();
  s.encoder_a = estimator_.options().encoder_a;
  s.encoder_b = estimator_.options().encoder_b;
  s.gyro_temp_coeff_a = estimator_.options().gyro_temp_coeff_a;
  s.gyro_temp_coeff_b = estimator_.options().gyro_temp_coeff_b;
  s.t = last_t_;
  return s;
}

void FusionCore::fill_health(twinspin_bus_Health& h) const {
  const EstimatorView v = view();
  const AlignmentProgress& a = v.alignment;
  h.alignment.aligning = a.aligning;
  h.alignment.still = a.still;
  h.alignment.still_known = a.still_known;
  h.alignment.waiting_for = waiting_code(a);
  h.alignment.elapsed_s = a.elapsed;
  h.alignment.tilt_sigma_rad = a.tilt_sigma;
  h.alignment.accel_bias_sigma_mps2 = a.accel_bias_sigma;
  h.alignment.rate_rms = a.rate_rms;
  const CalibrationStatus& c = calibration_.status();
  h.calibration.state = calibration_code(c.state);
  h.calibration.failure = failure_code(c.failure);
  h.calibration.progress = c.progress;
  h.calibration.duration_s = c.duration_s;
  h.calibration.table_rate = c.table_rate;
  h.calibration.residual_rms_a = c.residual_rms_a;
  h.calibration.residual_rms_b = c.residual_rms_b;
  h.calibration.correction_a = largest_correction(estimator_.options().encoder_a);
  h.calibration.correction_b = largest_correction(estimator_.options().encoder_b);
  const EstimatorStats& st = estimator_.stats();
  const GnssStatus g = estimator_.gnss_status();
  h.gnss_fixes = gnss_.received;
  h.gnss.received = gnss_.received;
  h.gnss.invalid = gnss_.invalid;
  h.gnss.unused = gnss_.unused;
  h.gnss.refused_future = gnss_.future;
  h.gnss.refused_stale = gnss_.stale;
  h.gnss.refused_speed = gnss_.speed;
  h.gnss.given = st.gnss_fixes;
  h.gnss.used = st.gnss_used;
  h.gnss.rejected_gate = st.gnss_rejected_gate;
  h.gnss.rejected_accuracy = st.gnss_rejected_accuracy;
  h.gnss.dropped = st.gnss_dropped;
  h.gnss.requested = modes_.gnss_requested();
  h.gnss.aided = g.aided;
  h.gnss.last_fix_age_s = gnss_.any ? last_t_ - gnss_.last_t : -1.0;
  h.gnss.last_nis = g.last_nis;
  for (int i = 0; i < 2; ++i) {
    h.gnss.innovation_en[i] = g.last_innovation(i);
    h.gnss.sigma_velocity_mps[i] = g.sigma_velocity(i);
  }
  twinspin_bus_EstimatorHealth& e = h.estimator;
  e.invalid_samples = st.invalid_samples;
  e.gaps = st.gaps;
  e.gap_time_s = st.gap_time;
  e.bank_outliers = st.bank_outliers;
  e.bank_resets = st.bank_resets;
  e.gravity_used = st.gravity_used;
  e.gravity_skipped = st.gravity_skipped;
  e.gravity_rejected = st.gravity_rejected;
  e.gravity_recovered = st.gravity_recovered;
  e.earth_rate_used = st.earth_rate_used;
  e.earth_rate_rejected = st.earth_rate_rejected;
}

}  // namespace twinspin::daemon
