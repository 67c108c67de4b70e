#include "daemon/fusion_core.h"

#include <algorithm>
#include <cmath>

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

}  // namespace

FusionCore::FusionCore(const EstimatorOptions& estimator, const PublishConfig& publish, const ModeOptions& modes,
                       Outputs& out)
    : options_(estimator), publish_(publish), out_(out), modes_(modes) {
  estimator_.emplace(options_);
}

void FusionCore::restart(double heading) {
  const EstimatorStats& st = estimator_->stats();
  steps_before_ += st.filter_steps;
  pseudo_before_ += st.pseudo_updates;
  nis_before_ += st.nis_sum;
  options_.initial_heading = heading;
  estimator_.emplace(options_);
  align_start_t_ = -1.0;
  have_prev_ = false;
}

double FusionCore::mean_nis() const {
  const EstimatorStats& st = estimator_->stats();
  const auto n = static_cast<double>(pseudo_before_ + st.pseudo_updates);
  return n > 0 ? (nis_before_ + st.nis_sum) / n : 0.0;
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

void FusionCore::on_sample(const SyncedSample& s, std::int64_t stamp_ns) {
  ++samples_;
  last_t_ = s.t;
  track(imu_a_, s.valid_a, s.t);
  track(imu_b_, s.valid_b, s.t);
  if (align_start_t_ < 0.0) align_start_t_ = s.t;
  if (publish_.samples) out_.sample(bus::to_sample(s, stamp_ns, seq_samples_++));
  if (!estimator_->process(s, estimate_)) return;

  if (have_prev_ && s.t > t_prev_) {
    Quat dq = q_prev_.conjugate() * estimate_.q_b_n;
    if (dq.w() < 0) dq.coeffs() = -dq.coeffs();
    omega_nb_b_ = 2.0 * dq.vec() / (s.t - t_prev_);
  }
  q_prev_ = estimate_.q_b_n;
  t_prev_ = s.t;
  have_prev_ = true;
  mode_ = modes_.update(estimate_.mode, stamp_ns);

  if (due(s.t, publish_.attitude_hz, last_attitude_slot_))
    out_.attitude(bus::to_attitude(estimate_, omega_nb_b_, mode_, stamp_ns, seq_attitude_++));
  if (due(s.t, publish_.estimates_hz, last_estimates_slot_))
    out_.estimates(bus::to_estimates(estimate_, mode_, stamp_ns, seq_estimates_++));
}

CommandResult FusionCore::command(const CommandRequest& cmd, std::int64_t now_ns) {
  EstimatorView view;
  view.mode = estimate_.mode;
  view.body_rate = omega_nb_b_.norm();
  view.level_remaining_s = align_start_t_ < 0.0 ? options_.level_duration
                                                : std::max(0.0, options_.level_duration - (last_t_ - align_start_t_));
  CommandResult r = modes_.handle(cmd, view, now_ns);
  if (r.restart_alignment) {
    restart(r.heading);
    mode_ = Mode::kAlignment;
  } else if (r.accepted) {
    mode_ = modes_.update(estimate_.mode, now_ns);
  }
  return r;
}

}  // namespace twinspin::daemon
