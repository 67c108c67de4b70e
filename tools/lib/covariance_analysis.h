// Covariance analysis of the error filter (docs/observability.md): the filter's own
// Riccati recursion — ErrorFilter's StepModel and covariance step — linearised at the true
// trajectory of a scenario instead of at an estimate, with noise-free readings. No Monte
// Carlo: the covariance after T s is what the filter would report on that motion for the
// given noise levels, and a state whose sigma stays at its prior is not observable there.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fusion/error_filter.h"

namespace twinspin::sim {
class RigSimulator;
}

namespace twinspin::tools {

/// The motion: MODEL.md §10 (still, then the paper's body motion) or a still base throughout.
enum class CovarianceScenario { kPaper, kStill };
[[nodiscard]] std::string_view to_string(CovarianceScenario s);
/// "paper", "still"; nullopt for anything else.
[[nodiscard]] std::optional<CovarianceScenario> covariance_scenario_from_string(std::string_view name);

struct TrajectoryOptions {
  CovarianceScenario scenario = CovarianceScenario::kPaper;
  double duration = 1200.0;       // s, T
  double still_duration = 600.0;  // s, the paper scenario's still part (MODEL.md §10)
  double rate_hz = 100.0;         // Hz, the filter's step rate
  /// The linearisation point: an ideal rig (no constant errors) when empty, else the
  /// Table 1 errors the simulator draws from this seed (constant biases).
  std::optional<std::uint64_t> error_seed;
};

/// The scenario's true trajectory as the filter's inputs: noise-free readings from the
/// rig simulator (interval means, point encoder angles at the true table angles) and the
/// true state at each sample.
class TrueTrajectory {
 public:
  /// Throws std::invalid_argument naming the option.
  explicit TrueTrajectory(const TrajectoryOptions& options);
  ~TrueTrajectory();
  TrueTrajectory(const TrueTrajectory&) = delete;
  TrueTrajectory& operator=(const TrueTrajectory&) = delete;

  /// The true state at the first sample (the start of the first step).
  [[nodiscard]] const FilterVec& x_start() const { return x_start_; }
  /// The next step: its input (interval (t_{k-1}, t_k]) and the true state at t_{k-1},
  /// where the step is linearised; false after the last.
  bool next(FilterInput& in, FilterVec& x_prev);
  /// The true state at the end of the last step (at the start, x_start()), and its time, s.
  [[nodiscard]] const FilterVec& x_now() const { return x_now_; }
  [[nodiscard]] double t_now() const { return t_now_; }
  /// Steps in the run.
  [[nodiscard]] std::size_t steps() const;

 private:
  std::unique_ptr<sim::RigSimulator> rig_;
  FilterVec x_start_ = FilterVec::Zero();
  FilterVec x_now_ = FilterVec::Zero();
  double t_now_ = 0.0;
};

/// One error filter's covariance, stepped with ErrorFilter::apply() on the StepModel of
/// build_step_model() at the true state of each step (the estimate is reset to the truth
/// before every step; the covariance does not depend on the measurements).
class CovarianceRecursion {
 public:
  explicit CovarianceRecursion(const ErrorFilterOptions& options);
  /// P = the filter's initial covariance (Table 1 priors from the options, table angles
  /// from the encoder variance); the attitude error starts at zero covariance, so its
  /// sigma is what the gyro errors add over the run.
  void start(const FilterVec& x_true);
  void step(const FilterInput& in, const FilterVec& x_prev);
  [[nodiscard]] const FilterMat& P() const { return filter_.P(); }
  [[nodiscard]] const FilterMat& P0() const { return P0_; }
  [[nodiscard]] const ErrorFilterOptions& options() const { return filter_.options(); }

 private:
  ErrorFilter filter_;
  FilterMat P0_ = FilterMat::Zero();
};

/// The grid's noise levels, as Table 1 gives them: gyro white noise per sample at 100 Hz
/// (rad/s; the density is sigma / sqrt(100 Hz) at any rate) and encoder white noise (rad).
struct NoisePoint {
  double gyro_sigma = 0.0;
  double encoder_sigma = 0.0;
};

/// The filter options of `base` with the noise of p (both IMUs, every axis).
[[nodiscard]] ErrorFilterOptions with_noise(const ErrorFilterOptions& base, const NoisePoint& p);

/// The covariance of each filter after the run, all stepped in one pass over the
/// trajectory; observe(t, done, total, recursions) after every step (t: the time the step
/// ended, s; may be empty), for progress and intermediate covariances.
struct CovarianceResult {
  FilterMat P0;
  FilterMat P;
};
using StepObserver = std::function<void(double, std::size_t, std::size_t, const std::vector<CovarianceRecursion>&)>;
[[nodiscard]] std::vector<CovarianceResult> propagate(const TrajectoryOptions& trajectory,
                                                      const std::vector<ErrorFilterOptions>& filters,
                                                      const StepObserver& observe = {});

/// What one state's sigma did: sigma after the run against the prior's.
struct StateSigma {
  std::string name;    // state::names()
  double prior = 0.0;  // SI
  double sigma = 0.0;  // SI (NaN if the recursion lost positive definiteness)
  /// sigma >= ratio * prior: the run taught the filter nothing about the state.
  [[nodiscard]] bool unobservable(double ratio) const { return !(sigma < ratio * prior); }
  /// A state with a zero prior is switched off (its rows and columns stay zero).
  [[nodiscard]] bool active() const { return prior > 0.0; }
};
/// Every state of state::names() (in the layout's order) from a result.
[[nodiscard]] std::vector<StateSigma> state_sigmas(const CovarianceResult& r);
/// The attitude error psi (n frame: E, N, U), rad, from a result.
[[nodiscard]] Vec3 attitude_sigma(const CovarianceResult& r);

}  // namespace twinspin::tools
