// TwinEstimator's GNSS-aided mode (MODEL.md §8, eq. (7)): the buffered fixes, the start
// and end of the aiding, the velocity-error updates and their removal from the integrated
// velocity (twin_estimator.h).
#include <algorithm>
#include <cmath>

#include "fusion/earth.h"
#include "fusion/twin_estimator.h"

namespace twinspin {

using namespace state;

bool TwinEstimator::add_gnss(const GnssFix& fix) {
  ++stats_.gnss_fixes;
  const bool stale = window_.size() > 2 * lag_ + 1 && fix.t <= window_[window_.size() - 1 - lag_].t;
  if (!std::isfinite(fix.t) || !fix.v_n.head<2>().allFinite() || stale) {
    ++stats_.gnss_dropped;
    return false;
  }
  if (gnss_pending_.size() == gnss_pending_.capacity()) ++stats_.gnss_dropped;  // the oldest goes
  gnss_pending_.push(fix);
  return true;
}

GnssStatus TwinEstimator::gnss_status() const {
  GnssStatus g = gnss_;
  g.sigma_velocity = bank_.velocity_covariance().diagonal().cwiseMax(0.0).cwiseSqrt();
  g.accel_bias = bank_.x().segment<2>(kDA);
  g.sigma_accel_bias = bank_.accel_bias_covariance().diagonal().cwiseMax(0.0).cwiseSqrt();
  return g;
}

void TwinEstimator::end_gnss() {
  while (gnss_pending_.size() > 0) gnss_pending_.pop_oldest();
  if (gnss_.aided) stop_aiding();
  gnss_candidate_ = false;
}

void TwinEstimator::velocity_input(FilterInput& in, std::size_t center) const {
  // The specific force inside the Jacobian: the mean over the window around the centre
  // without the centre sample itself, so that its accelerometer noise (the same noise the
  // velocity integrated) is not in the coefficients (the errors-in-variables remedy of
  // MODEL.md §5 for the gyro rows: on a still base the raw per-sample noise, 0.04 m/s^2,
  // would look like horizontal acceleration that makes the heading observable).
  Vec3 f_n = Vec3::Zero();
  int n = 0;
  const std::size_t first = center >= lag_ ? center - lag_ : 0, last = std::min(center + lag_, trace_.size() - 1);
  for (std::size_t i = first; i <= last; ++i) {
    if (i == center || !trace_[i].active) continue;
    f_n += trace_[i].f_n;
    ++n;
  }
  if (n == 0)
    f_n = trace_[center].f_n;
  else
    f_n /= n;
  const double lat = attitude_.lat();
  const double r_lambda = earth::prime_vertical_radius(lat) + attitude_.h();
  in.velocity_active = true;
  in.f_n = f_n;
  in.transport = Vec3(1.0 / (earth::meridian_radius(lat) + attitude_.h()), 1.0 / r_lambda,
                      options_.gnss.vertical_transport ? std::tan(lat) / r_lambda : 0.0);
  in.coriolis_u = 2.0 * earth::kOmega * std::sin(lat);
}

void TwinEstimator::use_gnss(double t_c, std::size_t center) {
  // The fixes the filter's time has reached, each against the velocity the attitude had
  // integrated at its time (the trace), once the attitude runs.
  while (gnss_pending_.size() > 0 && gnss_pending_[0].t <= t_c) {
    const GnssFix fix = gnss_pending_[0];
    gnss_pending_.pop_oldest();
    // The aiding needs the velocity integrated from the accelerometers (attitude.h).
    const bool integrates = options_.attitude.velocity_source == AttitudeOptions::VelocitySource::kAccelerometers;
    if (align_.aligning() || !trace_[center].active || !integrates) {
      ++stats_.gnss_dropped;
      continue;
    }
    use_fix(fix, center);
  }
  if (gnss_.aided && t_c - gnss_.last_fix_t > options_.gnss.timeout) stop_aiding();
}

void TwinEstimator::use_fix(const GnssFix& fix, std::size_t center) {
  const double sigma = std::isfinite(fix.sigma_v) ? fix.sigma_v : options_.gnss.default_sigma_v;
  if (!(sigma <= options_.gnss.max_sigma_v) || !(sigma > 0.0)) {
    ++stats_.gnss_rejected_accuracy;
    return;
  }
  // The integrated velocity at fix.t: linear between the samples around it (the fix lies
  // in the filter's latest interval unless it came late).
  const double t0 = window_[center - 1].t, t1 = window_[center].t;
  const bool prev_ok = trace_[center - 1].active;
  const double w = prev_ok ? std::clamp((fix.t - t0) / (t1 - t0), 0.0, 1.0) : 1.0;
  const Vec3 v_int = (1.0 - w) * trace_[center - 1].v_n + w * trace_[center].v_n;
  // Measurement z = v_integrated - v_gnss = dV + n (MODEL.md §8).
  const Eigen::Vector2d z = v_int.head<2>() - fix.v_n.head<2>();
  const double R = sigma * sigma;
  if (!gnss_.aided) {
    // Two fixes in a row that agree about the integrated velocity's error (the unaided
    // error changes little between fixes) start the aiding; else the newer waits for the
    // next one.
    const Eigen::Vector2d d = z - gnss_candidate_z_;
    const double nis = d.squaredNorm() / (R + gnss_candidate_R_);
    const bool confirmed = gnss_candidate_ && nis <= options_.gnss.nis_gate;
    if (gnss_candidate_ && !confirmed) ++stats_.gnss_rejected_gate;
    gnss_candidate_ = !confirmed;
    gnss_candidate_z_ = z;
    gnss_candidate_R_ = R;
    if (!confirmed) return;
    start_aiding(z, R, center);
    gnss_.last_fix_t = fix.t;
    stats_.gnss_used += 2;
    return;
  }
  const Eigen::Vector2d nu = z - bank_.x().segment<2>(kDV);
  gnss_.last_innovation = nu;
  gnss_.last_nis = velocity_nis(nu, bank_.velocity_covariance(), R);
  if (!(gnss_.last_nis <= options_.gnss.nis_gate)) {
    ++stats_.gnss_rejected_gate;
    return;
  }
  bank_.update_velocity(z, R);
  ++stats_.gnss_used;
  gnss_.last_fix_t = fix.t;
  // The estimate leaves the filter and goes into the integrated velocity, like psi^.
  const Eigen::Vector2d dv_hat = bank_.x().segment<2>(kDV);
  shift_velocity(-dv_hat, center);
  bank_.remove_velocity_error(dv_hat);
  gnss_.velocity_correction = -dv_hat;
}

void TwinEstimator::start_aiding(const Eigen::Vector2d& z, double R, std::size_t center) {
  // The unaided velocity can be off by tens of m/s (Schuler loop, accelerometer biases):
  // it is reset to the fix, and dV starts with the fix's variance, uncorrelated.
  shift_velocity(-z, center);
  bank_.start_velocity(R * Eigen::Matrix2d::Identity());
  gnss_.aided = true;
  gnss_.velocity_correction = -z;
  gnss_.last_innovation = z;
  gnss_.last_nis = 0.0;
  attitude_.set_vertical_transport(options_.gnss.vertical_transport);
}

void TwinEstimator::stop_aiding() {
  // Marginalise dV (no jump in any other estimate); the attitude goes on as before.
  bank_.stop_velocity();
  gnss_.aided = false;
  gnss_candidate_ = false;
  attitude_.set_vertical_transport(options_.attitude.vertical_transport_from_accelerometers);
}

void TwinEstimator::shift_velocity(const Eigen::Vector2d& dv, std::size_t center) {
  const Vec3 d(dv.x(), dv.y(), 0.0);
  attitude_.set_velocity(attitude_.v_n() + d);
  for (std::size_t i = center; i < trace_.size(); ++i) trace_[i].v_n += d;
}

}  // namespace twinspin
