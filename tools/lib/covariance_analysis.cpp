#include "tools/lib/covariance_analysis.h"

#include <cmath>
#include <stdexcept>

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

TrueTrajectory::TrueTrajectory(const TrajectoryOptions& options)
    : rig_(std::make_unique<sim::RigSimulator>(simulation(options))) {
  SyncedSample s;
  TruthRow t;
  if (!rig_->next(s, t)) throw std::invalid_argument("duration: shorter than two samples");
  x_start_ = x_now_ = filter_state(t, rig_->constants());
  t_now_ = t.t;
}

TrueTrajectory::~TrueTrajectory() = default;

std::size_t TrueTrajectory::steps() const { return rig_->sample_count() - 1; }

bool TrueTrajectory::next(FilterInput& in, FilterVec& x_prev) {
  SyncedSample s;
  TruthRow t;
  sim::TruthRates rates;
  if (!rig_->next(s, t, rates)) return false;
  in = FilterInput{};
  in.dt = rates.t_end - rates.t_begin;
  in.gyro.gyro_a = in.gyro.gyro_a_f = s.gyro_a;  // noise-free: the F readings are the readings
  in.gyro.gyro_b = in.gyro.gyro_b_f = s.gyro_b;
  in.enc_a = s.enc_a;
  in.enc_b = s.enc_b;
  in.attitude_active = true;
  in.C_b_n = t.q_b_n.toRotationMatrix();
  in.omega_used = rates.omega_ib_b_mean;
  x_prev = x_now_;
  x_now_ = filter_state(t, rig_->constants());
  t_now_ = t.t;
  return true;
}

CovarianceRecursion::CovarianceRecursion(const ErrorFilterOptions& options) : filter_(options) {}

void CovarianceRecursion::start(const FilterVec& x_true) {
  filter_.reset(x_true, filter_.initial_covariance());
  filter_.start_attitude(Mat3::Zero());
  P0_ = filter_.P();
}

void CovarianceRecursion::step(const FilterInput& in, const FilterVec& x_prev) {
  // Linearised at the truth: the estimate is the true state before every step (the
  // covariance keeps what the filter learnt), the model the filter's own.
  filter_.reset(x_prev, filter_.P());
  const StepModel m = build_step_model(x_prev, in, filter_.options());
  filter_.apply(&m, in);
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
                                        const std::vector<ErrorFilterOptions>& filters, const StepObserver& observe) {
  TrueTrajectory traj(trajectory);
  std::vector<CovarianceRecursion> rec;
  rec.reserve(filters.size());
  for (const ErrorFilterOptions& o : filters) {
    rec.emplace_back(o);
    rec.back().start(traj.x_start());
  }
  FilterInput in;
  FilterVec x_prev;
  const std::size_t total = traj.steps();
  std::size_t done = 0;
  while (traj.next(in, x_prev)) {
    for (CovarianceRecursion& r : rec) r.step(in, x_prev);
    ++done;
    if (observe) observe(traj.t_now(), done, total, rec);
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

Vec3 attitude_sigma(const CovarianceResult& r) { return r.P.diagonal().segment<3>(state::kPsi).cwiseSqrt(); }

}  // namespace twinspin::tools
