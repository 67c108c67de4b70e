#include "fusion/alignment.h"

#include <algorithm>
#include <cmath>

#include "fusion/attitude.h"

namespace twinspin {

double accel_bias_sigma(const AccelAlignment& fit) {
  return fit.P.diagonal().segment<6>(3).cwiseMax(0.0).cwiseSqrt().maxCoeff();  // [f_b, da_A, da_B, delta]
}

Alignment::Alignment(const AlignmentSettings& settings, const std::optional<ErrorPrior>& prior)
    : settings_(settings),
      accel_sample_variance_(settings.accel_noise_100hz * settings.accel_noise_100hz),
      accel_align_(settings.accel_noise_100hz) {
  if (prior) {
    accel_bias_a_ = prior->accel_bias_a;
    accel_bias_b_ = prior->accel_bias_b;
  }
}

void Alignment::set_sample_interval(double dt) {
  // The accelerometer noise was given per sample at 100 Hz: per sample at this rate.
  const double sigma = settings_.accel_noise_100hz * std::sqrt(0.01 / dt);
  accel_sample_variance_ = sigma * sigma;
  accel_align_ = AccelBiasAlignment(sigma);
}

bool Alignment::add(const SyncedSample& s, const Vec3& f_ib_b, const Eigen::Vector2d& phi_mid, bool interval,
                    const Stillness& still, const DeltaPrior& delta) {
  // Motion voids what was averaged so far.
  if (still.window_full && !still.still) {
    restart_levelling();
    return false;
  }
  if (level_n_ == 0) level_start_t_ = s.t;
  if (s.valid_a || s.valid_b) {
    level_sum_f_ += f_ib_b;
    ++level_n_;
  }
  // Interval-mean accelerometers against the table angles at the interval's middle.
  if (settings_.align_accelerometers && s.valid_a && s.valid_b && interval) {
    accel_align_.add(phi_mid(0), phi_mid(1), delta.delta, s.acc_a, s.acc_b);
  }
  // (The fit behind progress()'s sigmas is solved only once the levelling time is in.)
  const bool levelling_done = level_n_ > 0 && s.t - level_start_t_ >= settings_.level_duration;
  return settings_.when.finish_automatically && levelling_done &&
         progress(still, s.t, delta).waiting_for == AlignmentWait::kReady;
}

AlignedAttitude Alignment::finish(const DeltaPrior& delta) {
  AlignedAttitude a;
  a.attitude = levelled_attitude();
  a.tilt_variance = settings_.level_tilt_sigma * settings_.level_tilt_sigma;
  if (settings_.align_accelerometers) {
    const AccelAlignment fit = accel_fit(delta);
    if (fit_usable(fit)) {
      fit_ = fit;
      accel_bias_a_ = fit.bias_a;
      accel_bias_b_ = fit.bias_b;
      a.attitude = fit.attitude;
      a.tilt_variance = std::max(fit.sigma.pitch * fit.sigma.pitch, fit.sigma.roll * fit.sigma.roll);
    }
  }
  a.heading_variance = settings_.heading_sigma * settings_.heading_sigma;
  aligning_ = false;
  return a;
}

AlignmentVerdict Alignment::may_finish(const Stillness& still) const {
  AlignmentVerdict v;
  if (const AlignmentWait b = blocked(still); b != AlignmentWait::kReady) {
    v.reason = alignment_wait_text(b);
  } else if (level_n_ == 0) {
    v.reason = "no still samples yet";
  } else {
    v.finished = true;
  }
  return v;
}

void Alignment::restart(std::optional<double> heading, double heading_sigma) {
  if (heading) {
    settings_.heading = *heading;
    settings_.heading_sigma = heading_sigma;
  }
  aligning_ = true;
  restart_levelling();
}

bool Alignment::set_heading(double heading, double heading_sigma) {
  if (!aligning_) return false;
  settings_.heading = heading;
  settings_.heading_sigma = heading_sigma;
  return true;
}

Euler Alignment::levelled_attitude() const {
  if (level_n_ == 0) return Euler{settings_.heading, 0.0, 0.0};
  return level_from_accelerometers(level_sum_f_ / static_cast<double>(level_n_), settings_.heading);
}

Euler Alignment::levelled_sigma() const {
  return Euler{settings_.heading_sigma, settings_.level_tilt_sigma, settings_.level_tilt_sigma};
}

double Alignment::levelled_tilt_variance() const {
  if (level_n_ == 0) return 0.0;
  // The mean of n samples (at least one IMU each) has white noise sigma^2 / n per axis at
  // most; a horizontal error e of f_b tilts by e / |f_b|.
  const double n = static_cast<double>(level_n_);
  const double f2 = (level_sum_f_ / n).squaredNorm();
  return settings_.level_tilt_sigma * settings_.level_tilt_sigma + (f2 > 0.0 ? accel_sample_variance_ / (n * f2) : 0.0);
}

AccelAlignment Alignment::accel_fit(const DeltaPrior& delta) const {
  // delta is not observable from still accelerometers (accel_bias_alignment.h): its prior
  // is what the filters know of it now (Table 1 at the first start, learnt after a prior).
  return accel_align_.solve(settings_.heading, delta.delta, delta.sigma);
}

bool Alignment::fit_usable(const AccelAlignment& fit) const {
  // The fit replaces the mean levelling only where it is better: a tilt sigma below the
  // mean's (the delta prior costs ~ sigma_delta |roll| in pitch) and biases within the
  // limit (else they stay at their prior and the mean levelling stands).
  return fit.ok && fit.sigma.pitch < settings_.level_tilt_sigma && fit.sigma.roll < settings_.level_tilt_sigma &&
         accel_bias_sigma(fit) <= settings_.when.max_accel_bias_sigma;
}

void Alignment::restart_levelling() {
  level_n_ = 0;
  level_sum_f_.setZero();
  accel_align_.reset();
}

AlignmentWait Alignment::blocked(const Stillness& still) const {
  if (!aligning_) return AlignmentWait::kNotAligning;
  if (!still.window_full) return AlignmentWait::kStillnessUnknown;
  if (!still.still) return AlignmentWait::kVehicleMoving;
  return AlignmentWait::kReady;
}

AlignmentProgress Alignment::progress(const Stillness& still, double t, const DeltaPrior& delta) const {
  AlignmentProgress p;
  p.aligning = aligning_;
  p.still = still.still;
  p.still_known = still.window_full;
  p.rate_rms = still.rate_rms;
  if (!p.aligning) {
    p.waiting_for = AlignmentWait::kNotAligning;
    return p;
  }
  p.elapsed = level_n_ > 0 ? t - level_start_t_ : 0.0;
  p.tilt_sigma = settings_.level_tilt_sigma;
  if (settings_.align_accelerometers) {
    const AccelAlignment fit = accel_fit(delta);
    if (fit_usable(fit)) {
      p.tilt_sigma = std::max(fit.sigma.pitch, fit.sigma.roll);
      p.accel_bias_sigma = accel_bias_sigma(fit);
    }
  }
  // What is still missing (kReady: the alignment may end now).
  if (const AlignmentWait b = blocked(still); b != AlignmentWait::kReady) {
    p.waiting_for = b;
  } else if (level_n_ == 0 || p.elapsed < settings_.level_duration) {
    p.waiting_for = AlignmentWait::kLevelling;
  } else if (p.tilt_sigma > settings_.when.max_tilt_sigma) {
    p.waiting_for = AlignmentWait::kTiltSigma;
  } else {
    p.waiting_for = AlignmentWait::kReady;
  }
  return p;
}

}  // namespace twinspin
