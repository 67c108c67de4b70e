// Covariance analysis of the error filter (docs/observability.md): the filter's own
// Riccati recursion — ErrorFilter's StepModel and covariance step — linearised at the true
// trajectory of a scenario instead of at an estimate, with noise-free readings made into
// the filter's input by the estimator's own code (filter_readings.h), optionally with the
// estimator's Earth-rate update while still (earth_rate_updater.h). No Monte Carlo: the
// covariance after T s is what the filter would report on that motion for the given noise
// levels, and a state whose sigma stays at its prior is not observable there.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fusion/earth_rate_updater.h"
#include "fusion/error_filter.h"
#include "fusion/twin_estimator.h"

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
  /// The estimator's smoothing half window, s: the readings inside F (the accelerometers
  /// for G, IMU B's rate derivative for tau) are its fit over the noise-free samples, as
  /// the estimator gives them to the filter (filter_readings.h), and the run starts and
  /// ends that much inside the simulation; 0: raw readings, no rate derivative (tau unseen).
  double smoothing_half_window = EstimatorOptions{}.smoothing_half_window;
  /// The linearisation point: an ideal rig (no constant errors) when empty, else the
  /// Table 1 errors the simulator draws from this seed (constant biases).
  std::optional<std::uint64_t> error_seed;
};

/// What the Earth-rate update needs of where the trajectory is: latitude (rad) and the
/// normal gravity there (m/s^2).
struct Site {
  double latitude = 0.0;
  double gravity = 0.0;
};

/// One step of the trajectory: the filter's input for the interval (t_{k-1}, t_k] and
/// the true states where the step and the updates after it are linearised.
struct TrueStep {
  FilterInput in;
  FilterVec x_prev = FilterVec::Zero();  // at t_{k-1}
  FilterVec x_now = FilterVec::Zero();   // at t_k
  double t = 0.0;                        // s, t_k
  /// The body at rest over the interval (the scenario's still part): where the
  /// estimator's stillness detector says still and it makes the Earth-rate update.
  bool still = false;
};

/// The scenario's true trajectory as the filter's inputs: noise-free readings from the
/// rig simulator (interval means, point encoder angles at the true table angles) made
/// into the filter's input by the estimator's own code (filter_readings(), with the true
/// accelerometer biases; the attitude fields from the truth), and the true state at each
/// sample. Steps run over the samples the estimator's filter reaches: the first and last
/// lag (the smoothing half window) samples only feed the fit.
class TrueTrajectory {
 public:
  /// Throws std::invalid_argument naming the option.
  explicit TrueTrajectory(const TrajectoryOptions& options);
  ~TrueTrajectory();
  TrueTrajectory(const TrueTrajectory&) = delete;
  TrueTrajectory& operator=(const TrueTrajectory&) = delete;

  /// The true state at the start of the first step.
  [[nodiscard]] const FilterVec& x_start() const { return x_start_; }
  /// The next step; false after the last.
  bool next(TrueStep& step);
  /// Steps in the run.
  [[nodiscard]] std::size_t steps() const;
  /// The filter's lag behind the newest sample, samples (smoothing_lag()).
  [[nodiscard]] std::size_t lag() const { return lag_; }
  [[nodiscard]] const Site& site() const { return site_; }

 private:
  struct Buffers;
  /// One more simulator row into the buffers; false after the last.
  bool pull();

  TrajectoryOptions options_;
  std::unique_ptr<sim::RigSimulator> rig_;
  std::unique_ptr<Buffers> buffers_;
  std::size_t lag_ = 0;
  Site site_;
  FilterVec x_start_ = FilterVec::Zero();
};

/// What the recursions do besides the filter step.
struct RecursionUpdates {
  /// The estimator's Earth-rate update (EarthRateUpdater::measurement(), default options)
  /// after every step on a still body, at the true state; ungated (noise-free readings at
  /// the truth leave no innovation to gate). The attitude error psi then starts at the
  /// estimator's levelling and heading sigmas (EstimatorOptions), which the update
  /// measures, instead of at zero.
  bool earth_rate = false;
};

/// One error filter's covariance, stepped with ErrorFilter::apply() on the StepModel of
/// build_step_model() at the true state of each step (the estimate is reset to the truth
/// before every step; the covariance does not depend on the measurements).
class CovarianceRecursion {
 public:
  /// site: where the Earth-rate updates are made (with updates.earth_rate).
  CovarianceRecursion(const ErrorFilterOptions& options, const RecursionUpdates& updates = {}, const Site& site = {});
  /// P = the filter's initial covariance (Table 1 priors from the options, table angles
  /// from the encoder variance); without the Earth-rate update the attitude error starts
  /// at zero covariance, so its sigma is what the gyro errors add over the run.
  void start(const FilterVec& x_true);
  void step(const TrueStep& step);
  [[nodiscard]] const FilterMat& P() const { return filter_.P(); }
  [[nodiscard]] const FilterMat& P0() const { return P0_; }
  [[nodiscard]] const ErrorFilterOptions& options() const { return filter_.options(); }

 private:
  ErrorFilter filter_;
  std::optional<EarthRateUpdater> earth_rate_;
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
                                                      const RecursionUpdates& updates = {},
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
/// The part of G common to both IMUs and isotropic, G_A = G_B = k E (MODEL.md §11, end):
/// k = the mean of the six diagonal entries of G_A, G_B, which the gyro difference cannot
/// see at any motion. Named "gs_common" (rad/s per m/s^2); prior 0 without the rig states.
[[nodiscard]] StateSigma common_g_sensitivity_sigma(const CovarianceResult& r);
/// The attitude error psi (n frame: E, N, U), rad, from a result.
[[nodiscard]] Vec3 attitude_sigma(const CovarianceResult& r);

}  // namespace twinspin::tools
