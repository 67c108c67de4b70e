#include "tools/lib/covariance_analysis.h"

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "fusion/earth.h"
#include "fusion/filter_readings.h"
#include "sensors/sim/rig_simulator.h"
#include "sensors/truth_state.h"

namespace twinspin::tools {

std::string_view to_string(CovarianceScenario s) { return s == CovarianceScenario::kPaper ? "paper" : "still"; }

std::optional<CovarianceScenario> covariance_scenario_from_string(std::string_view name) {
  if (name == "paper") return CovarianceScenario::kPaper;
  if (name == "still") return CovarianceScenario::kStill;
  return std::nullopt;
}

namespace {

// The simulator run behind a trajectory: the scenario's motion with every random error
// source silent (noise, bias walk, encoder error and quantisation), so the readings are
// the truth model's (MODEL.md §4) and the errors, if any, are constants.
sim::SimOptions simulation(const TrajectoryOptions& o) {
  if (!(o.duration > 0.0) || !std::isfinite(o.duration))
    throw std::invalid_argument("duration: must be a positive number of seconds");
  if (!(o.still_duration >= 0.0) || !std::isfinite(o.still_duration))
    throw std::invalid_argument("still_duration: must be a non-negative number of seconds");
  sim::SimOptions so;
  so.duration = o.duration;
  so.rate_hz = o.rate_hz;
  so.profile.kind = o.scenario == CovarianceScenario::kPaper ? sim::ProfileKind::kPaper : sim::ProfileKind::kStill;
  so.profile.still_duration = o.still_duration;
  so.errors_enabled = o.error_seed.has_value();
  so.seed = o.error_seed.value_or(1);
  so.theta = 0.0;
  so.theta_after_step = 0.0;
  so.gyro_noise_a = so.gyro_noise_b = Vec3::Zero();
  so.accel_noise_a = so.accel_noise_b = Vec3::Zero();
  so.encoder_noise = 0.0;
  so.encoder_resolution = 0.0;
  sim::validate(so);  // names the field (rate_hz, ...)
  return so;
}

FilterVec filter_state(const TruthRow& t, const TruthConstants& c) {
  FilterVec x = FilterVec::Zero();
  x.head<state::kN>() = true_state(t, c);
  return x;
}

}  // namespace

// What the estimator keeps of its recent samples (its smoothing window) and, aligned with
// it, the truth at each: the state, the attitude and the body rate over the interval.
struct TrueTrajectory::Buffers {
  struct Truth {
    FilterVec x = FilterVec::Zero();
    Mat3 C_b_n = Mat3::Identity();
    Vec3 omega_ib_b_mean = Vec3::Zero();
    double t = 0.0;
  };
  SampleWindow window;
  RingBuffer<Truth, kMaxSmoothingWindow> truth;
};

TrueTrajectory::TrueTrajectory(const TrajectoryOptions& options)
    : options_(options),
      rig_(std::make_unique<sim::RigSimulator>(simulation(options))),
      buffers_(std::make_unique<Buffers>()) {
  if (!(options.smoothing_half_window >= 0.0) || !std::isfinite(options.smoothing_half_window))
    throw std::invalid_argument("smoothing_half_window: must be a non-negative number of seconds");
  // The estimator's lag from its sample interval (the simulator's rows are 1 / rate_hz apart).
  lag_ = smoothing_lag(options.smoothing_half_window, 1.0 / rig_->rate_hz());
  const sim::SimOptions& so = rig_->options();
  site_ = Site{so.lat, earth::normal_gravity(so.lat, so.height)};
  // The first step is the estimator's: at the window's sample lag + 1, once 2 lag + 2 are in.
  while (buffers_->window.size() < 2 * lag_ + 1) {
    if (!pull()) break;
  }
  if (buffers_->window.size() < 2 * lag_ + 1 || rig_->samples_done() >= rig_->sample_count())
    throw std::invalid_argument("duration: shorter than two samples and twice the smoothing half window");
  x_start_ = buffers_->truth[lag_].x;
}

TrueTrajectory::~TrueTrajectory() = default;

std::size_t TrueTrajectory::steps() const { return rig_->sample_count() - 1 - 2 * lag_; }

bool TrueTrajectory::pull() {
  SyncedSample s;
  TruthRow t;
  sim::TruthRates rates;
  if (!rig_->next(s, t, rates)) return false;
  buffers_->window.push(s);
  buffers_->truth.push({filter_state(t, rig_->constants()), t.q_b_n.toRotationMatrix(), rates.omega_ib_b_mean, t.t});
  return true;
}

bool TrueTrajectory::next(TrueStep& step) {
  if (!pull()) return false;
  const SampleWindow& w = buffers_->window;
  const std::size_t center = w.size() - 1 - lag_;
  // The estimator's input (TwinEstimator::filter_input): its readings at the window's
  // centre, the accelerometers less their (true) biases; the attitude the truth's.
  const TruthConstants& c = rig_->constants();
  step.in = filter_readings(w, center, lag_, c.acc_bias_a, c.acc_bias_b);
  const Buffers::Truth& now = buffers_->truth[center];
  step.in.attitude_active = step.in.gyro_valid;
  step.in.C_b_n = now.C_b_n;
  step.in.omega_used = now.omega_ib_b_mean;
  step.x_prev = buffers_->truth[center - 1].x;
  step.x_now = now.x;
  step.t = now.t;
  step.still = options_.scenario == CovarianceScenario::kStill || now.t <= options_.still_duration;
  return true;
}

CovarianceRecursion::CovarianceRecursion(const ErrorFilterOptions& options, const RecursionUpdates& updates,
                                         const Site& site)
    : filter_(options) {
  if (updates.earth_rate) earth_rate_.emplace(EarthRateUpdateOptions{}, options, site.latitude, site.gravity);
}

void CovarianceRecursion::start(const FilterVec& x_true) {
  filter_.reset(x_true, filter_.initial_covariance());
  Mat3 P_psi = Mat3::Zero();
  if (earth_rate_) {
    // The estimator's attitude after levelling, with the given heading (twin_estimator.h).
    const EstimatorOptions e;
    const double tilt = e.level_tilt_sigma * e.level_tilt_sigma;
    P_psi = Vec3(tilt, tilt, e.initial_heading_sigma * e.initial_heading_sigma).asDiagonal();
  }
  filter_.start_attitude(P_psi);
  P0_ = filter_.P();
}

void CovarianceRecursion::step(const TrueStep& st) {
  // Linearised at the truth: the estimate is the true state before every step (the
  // covariance keeps what the filter learnt), the model the filter's own.
  filter_.reset(st.x_prev, filter_.P());
  const StepModel m = build_step_model(st.x_prev, st.in, filter_.options());
  filter_.apply(&m, st.in);
  if (!earth_rate_ || !st.still || !st.in.attitude_active) return;
  // TwinEstimator::run_filter: the Earth-rate update after the step, at its end.
  filter_.reset(st.x_now, filter_.P());
  const EarthRateMeasurement e = earth_rate_->measurement(st.x_now, st.in);
  const std::array<double, 3> nu = {e.innovation(0), e.innovation(1), e.innovation(2)};
  StepReport rep;
  filter_.update_scalars(e.H, nu, filter_.x(), 1.0, std::numeric_limits<double>::infinity(), 0b111U, rep);
}

ErrorFilterOptions with_noise(const ErrorFilterOptions& base, const NoisePoint& p) {
  ErrorFilterOptions o = base;
  // Table 1's sigma per sample at 100 Hz is the density sigma / sqrt(100 Hz) (MODEL.md §4).
  const double density = p.gyro_sigma / std::sqrt(100.0);
  o.gyro_noise_density_a = o.gyro_noise_density_b = Vec3::Constant(density);
  o.encoder_sigma = p.encoder_sigma;
  return o;
}

std::vector<CovarianceResult> propagate(const TrajectoryOptions& trajectory,
                                        const std::vector<ErrorFilterOptions>& filters, const RecursionUpdates& updates,
                                        const StepObserver& observe) {
  TrueTrajectory traj(trajectory);
  std::vector<CovarianceRecursion> rec;
  rec.reserve(filters.size());
  for (const ErrorFilterOptions& o : filters) {
    rec.emplace_back(o, updates, traj.site());
    rec.back().start(traj.x_start());
  }
  TrueStep st;
  const std::size_t total = traj.steps();
  std::size_t done = 0;
  while (traj.next(st)) {
    for (CovarianceRecursion& r : rec) r.step(st);
    ++done;
    if (observe) observe(st.t, done, total, rec);
  }
  std::vector<CovarianceResult> out;
  out.reserve(rec.size());
  for (const CovarianceRecursion& r : rec) out.push_back({r.P0(), r.P()});
  return out;
}

std::vector<StateSigma> state_sigmas(const CovarianceResult& r) {
  const auto& names = state::names();
  std::vector<StateSigma> out;
  out.reserve(names.size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    out.push_back({std::string(names[i]), std::sqrt(r.P0(k, k)), std::sqrt(r.P(k, k))});
  }
  return out;
}

StateSigma common_g_sensitivity_sigma(const CovarianceResult& r) {
  using state::c_index;
  FilterVec w = FilterVec::Zero();
  for (int i = 0; i < 3; ++i) w(c_index(state::kGA, i, i)) = w(c_index(state::kGB, i, i)) = 1.0 / 6.0;
  return {"gs_common", std::sqrt(w.dot(r.P0 * w)), std::sqrt(w.dot(r.P * w))};
}

Vec3 attitude_sigma(const CovarianceResult& r) { return r.P.diagonal().segment<3>(state::kPsi).cwiseSqrt(); }

}  // namespace twinspin::tools
