// The adaptive grid bank of MODEL.md §7: M error filters (error_filter.h), filter j tuned
// to the bias drift intensity theta^j on a grid over the prior; each step updates the
// weights by the filters' innovation likelihoods and combines
//   x^ = sum mu^j x^j,  P^x = sum mu^j (P^j + (x^j - x^)(x^j - x^)^T),
// theta^ and sigma_theta from theta_posterior.h.
//
// Cost. The step model (the rows of Phi, G, the pseudo-measurement) does not depend on
// theta: with BankLinearisation::kCombined it is built once per step at the combined
// estimate and each filter only applies it (ErrorFilter::apply shifts its predicted mean
// to first order), so a step costs one model build + M covariance updates, less than M
// separate EKF steps. The combined covariance is formed only when asked for (its
// diagonal and attitude block are cheap and formed per step).
//
// Weights, in log space: log mu^j <- alpha log mu^j + log N(nu^j; 0, S^j), alpha =
// exp(-dt / forgetting_time), then log-sum-exp normalisation: the posterior of theta on
// the grid. The mixing weights are that posterior with a floor (no filter is written
// off numerically); theta^ comes from the unfloored posterior. A step that
// is an outlier in every filter does not move the weights; outliers in every filter for
// collapse_time reset the bank.
//
// No heap allocation per step: the filters live in a vector sized at construction.
//
// Threads: the M filters' covariance updates are independent, so a caller with threads can
// give a RangeRunner (set_runner) that runs them on several cores; the model build, the
// weights and the combination stay on the calling thread. Every filter does the same
// arithmetic either way: the results are bit-identical with and without a runner.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "fusion/error_filter.h"
#include "fusion/error_prior.h"
#include "fusion/estimate.h"
#include "fusion/grid_bank_options.h"
#include "fusion/range_runner.h"
#include "fusion/theta_posterior.h"

namespace twinspin {

/// What one bank step reports.
struct BankReport {
  StepReport best;  // the step report of the filter with the largest weight
  std::size_t best_index = 0;
  bool outlier = false;  // an outlier in every filter: the weights did not move
  BankStatus status = BankStatus::kSingle;
};

/// A bank option out of range; option() names it (as in BankOptions).
class BankOptionError : public std::invalid_argument {
 public:
  BankOptionError(std::string option, const std::string& why)
      : std::invalid_argument("grid bank option " + option + ": " + why), option_(std::move(option)) {}
  [[nodiscard]] const std::string& option() const { return option_; }

 private:
  std::string option_;
};

/// The grid points for the options (theta of the single filter when size == 1).
/// Throws BankOptionError when the options are out of range.
std::vector<double> theta_grid(const BankOptions& bank, double single_theta);

/// Checks the options; throws BankOptionError naming the bad one.
void validate(const BankOptions& bank);

class GridBank {
 public:
  explicit GridBank(const ErrorFilterOptions& filter = {}, const BankOptions& bank = {});

  /// Every filter starts at the table angles with the Table 1 covariance; uniform weights.
  void reset(double phi_a, double phi_b);
  /// After reset(): every filter's error states (all but the table angles) and their
  /// covariance from a prior instead of Table 1, cross-covariances with the table angles
  /// zero; the weights from the prior's theta posterior, a Gaussian of standard deviation
  /// max(sigma_theta, grid step) (uniform when sigma_theta is 0). The single filter keeps
  /// its configured theta.
  void start_from(const ErrorPrior& prior);
  /// Shifts every filter's table-angle estimates by d (rad): a change of the encoder
  /// correction tables moves the angles the encoders report.
  void shift_table_angles(const Eigen::Vector2d& d);
  /// The attitude starts: psi = 0 with covariance P_psi in every filter.
  void start_attitude(const Mat3& P_psi);
  /// The caller has removed psi_hat (the combined attitude error) from its attitude:
  /// every filter's psi estimate is now relative to the corrected attitude.
  void remove_attitude_error(const Vec3& psi_hat);

  /// A gap in the samples (ErrorFilter's inflate_attitude and restart_table_angles in
  /// every filter; the weights do not move: no evidence).
  void inflate_attitude(const Mat3& Q_psi);
  void restart_table_angles(double dt, double phi_a, double phi_b);

  /// The velocity aiding starts / ends / its estimate was removed (ErrorFilter's
  /// start_velocity, stop_velocity, remove_velocity_error in every filter).
  void start_velocity(const Eigen::Matrix2d& P_dv);
  void stop_velocity();
  void remove_velocity_error(const Eigen::Vector2d& dv_hat);

  /// One step of every filter and of the weights.
  BankReport step(const FilterInput& in);
  /// Runs the filters' steps and scalar updates through runner (nullptr: on the calling
  /// thread, the default).
  /// The runner must outlive its use by this bank.
  void set_runner(RangeRunner* runner) { runner_ = runner; }
  /// A GNSS velocity update of every filter (ErrorFilter::update_velocity); its
  /// likelihood enters the weights like the step's innovations (no forgetting: no time
  /// passes).
  BankReport update_velocity(const Eigen::Vector2d& z, double R);
  /// Independent scalar measurements of every filter, one after the other
  /// (ErrorFilter::update_scalars: P changed once per filter; the filters through the
  /// runner like the steps): rows H[i] (at most ErrorFilter::kMaxScalarRows) and
  /// innovations at the combined estimate as it is on entry (each filter's own innovation
  /// follows to first order, innovation[i] - H[i] (x^j - x^), x^j as the rows before left
  /// it), noise variance R each. Each is gated: when the NIS of the filter of largest
  /// weight exceeds nis_gate it is not used. Returns how many were used; their likelihood
  /// enters the weights as for update_velocity (one weight update and combination for all).
  std::size_t update_scalars(std::span<const FilterRow> H, std::span<const double> innovation, double R,
                             double nis_gate);

  [[nodiscard]] std::size_t size() const { return filters_.size(); }
  [[nodiscard]] const ErrorFilter& filter(std::size_t j) const { return filters_[j]; }
  [[nodiscard]] double theta(std::size_t j) const { return theta_[j]; }
  [[nodiscard]] double weight(std::size_t j) const { return weight_[j]; }
  /// The normalised log-posterior of theta^j (MODEL.md §7's weights before the floor).
  [[nodiscard]] double log_posterior(std::size_t j) const { return log_posterior_[j]; }
  [[nodiscard]] const BankOptions& options() const { return options_; }
  [[nodiscard]] const ErrorFilterOptions& filter_options() const { return filters_.front().options(); }

  /// The combined estimate x^ (all 30 filter states) and the 27 of MODEL.md §5.
  [[nodiscard]] const FilterVec& x() const { return x_; }
  [[nodiscard]] StateVec model_state() const { return x_.head<state::kN>(); }
  /// The diagonal of the combined covariance P^x.
  [[nodiscard]] const FilterVec& variance() const { return variance_; }
  /// The combined covariance of the attitude-error states (rad^2, n frame).
  [[nodiscard]] Mat3 psi_covariance() const { return P_nav_.topLeftCorner<3, 3>(); }
  /// The combined covariance of the velocity-error states ((m/s)^2; zero while inactive).
  [[nodiscard]] Eigen::Matrix2d velocity_covariance() const { return P_nav_.block<2, 2>(3, 3); }
  /// The combined covariance of the specific-force bias states ((m/s^2)^2; zero while inactive).
  [[nodiscard]] Eigen::Matrix2d accel_bias_covariance() const { return P_nav_.bottomRightCorner<2, 2>(); }
  /// The full combined covariance P^x with the spread term (formed on request).
  [[nodiscard]] FilterMat covariance() const;
  [[nodiscard]] ThetaPosterior theta_estimate() const;
  [[nodiscard]] BankStatus status() const { return status_; }
  /// Resets after a collapse of every filter's likelihood so far.
  [[nodiscard]] std::uint64_t resets() const { return resets_; }
  /// Steps that were outliers in every filter (the weights did not move).
  [[nodiscard]] std::uint64_t outlier_steps() const { return outlier_steps_; }
  /// Puts the bank's theta, grid, weights and status into an estimate.
  void fill(Estimate& e) const;

  /// Table-angle rates and the corrected body rate of the combined estimate (as
  /// ErrorFilter::table_rates / body_rate of a single filter).
  [[nodiscard]] Eigen::Vector2d table_rates(double phi_a, double phi_b, const RateReadings& j) const;
  [[nodiscard]] Vec3 body_rate(double phi_a, double phi_b, const RateReadings& j) const;

 private:
  /// Returns true when the step reset the bank.
  bool update_weights(BankReport& rep, double dt, bool pseudo_used);
  /// Normalises the log-posterior and forms the mixing weights from it (with the floor).
  void mixing_from_posterior();
  /// Weights, combination and status after the filters' reports_ are in (and, with
  /// summarised, their summaries_).
  BankReport finish_step(double dt, bool pseudo_used, bool summarised);
  /// finish_step for a measurement update between steps (no time passes).
  BankReport finish_update();
  /// The combination from every filter (summarise(j) for all, then combine_summaries()).
  void combine();
  void combine_summaries();
  /// Copies what the combination reads of filter j's covariance into summaries_[j].
  void summarise(std::size_t j);
  /// Steps every filter with the model m (nullptr: each builds its own), through the runner.
  void run_filters(const StepModel* m, const FilterInput& in);
  /// body(j) for every filter j, through the runner when there is one (each call touches
  /// filter j and its own slots only).
  template <class Body>
  void for_each_filter(Body&& body) {
    if (runner_ == nullptr || size() < 2) {
      for (std::size_t j = 0; j < size(); ++j) body(j);
      return;
    }
    runner_->run(
        size(),
        [](void* b, std::size_t begin, std::size_t end) {
          for (std::size_t j = begin; j < end; ++j) (*static_cast<std::remove_reference_t<Body>*>(b))(j);
        },
        &body);
  }
  void collapse_reset();
  void uniform_weights();
  [[nodiscard]] BankStatus settled_status() const;

  BankOptions options_;
  RangeRunner* runner_ = nullptr;
  std::vector<ErrorFilter> filters_;
  std::vector<double> theta_;
  std::vector<double> log_posterior_;  // log p(theta^j | innovations so far), normalised
  std::vector<double> log_weight_;     // the mixing weights: the posterior with the floor
  std::vector<double> weight_;
  std::vector<StepReport> reports_;
  // What combine() reads of each filter's covariance, contiguous: the thread that stepped
  // the filter writes it (its diagonal alone spans one cache line per state), so the
  // combination on the caller's thread moves a few cache lines per filter between cores
  // instead of one per state.
  struct FilterSummary {
    FilterVec variance = FilterVec::Zero();
    Eigen::Matrix<double, 7, 7> P_nav = Eigen::Matrix<double, 7, 7>::Zero();
  };
  std::vector<FilterSummary> summaries_;
  FilterVec x_ = FilterVec::Zero();
  FilterVec variance_ = FilterVec::Zero();
  // The combined covariance of psi, dV and b (states kPsi .. kDA + 1, contiguous).
  Eigen::Matrix<double, 7, 7> P_nav_ = Eigen::Matrix<double, 7, 7>::Zero();
  BankStatus status_ = BankStatus::kSingle;
  double outlier_run_time_ = 0.0;  // s of outliers in every filter without a break
  std::uint64_t resets_ = 0;
  std::uint64_t outlier_steps_ = 0;
};

}  // namespace twinspin
