#include "fusion/grid_bank.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

namespace twinspin {

using namespace state;

namespace {

[[noreturn]] void bad(const std::string& option, const std::string& why) { throw BankOptionError(option, why); }

// log-sum-exp normalisation in place: sum exp(l) = 1 afterwards.
void normalise_log(std::vector<double>& l) {
  const double m = *std::max_element(l.begin(), l.end());
  double s = 0.0;
  for (double v : l) s += std::exp(v - m);
  const double lse = m + std::log(s);
  for (double& v : l) v -= lse;
}

}  // namespace

void validate(const BankOptions& b) {
  if (b.size < 1 || b.size > kMaxBankSize) bad("size", "must be 1.." + std::to_string(kMaxBankSize));
  if (!std::isfinite(b.theta_min) || b.theta_min < 0.0) bad("theta_min", "must be finite and >= 0");
  if (!std::isfinite(b.theta_max) || (b.size > 1 && !(b.theta_max > b.theta_min))) {
    bad("theta_max", "must be finite and > theta_min");
  }
  if (b.spacing == GridSpacing::kGeometric && b.size > 1 && !(b.theta_min > 0.0)) {
    bad("theta_min", "must be > 0 for a geometric grid");
  }
  if (!std::isfinite(b.forgetting_time) || b.forgetting_time < 0.0) bad("forgetting_time", "must be >= 0 s");
  if (!(b.weight_floor >= 0.0) || !(b.weight_floor * static_cast<double>(b.size) < 1.0)) {
    bad("weight_floor", "must be >= 0 and below 1 / size");
  }
  if (!(b.outlier_nis > 0.0)) bad("outlier_nis", "must be > 0");
  if (!(b.collapse_time > 0.0) || !std::isfinite(b.collapse_time)) bad("collapse_time", "must be > 0 s");
  if (!(b.locked_effective_count >= 1.0)) bad("locked_effective_count", "must be >= 1");
}

std::vector<double> theta_grid(const BankOptions& b, double single_theta) {
  validate(b);
  if (b.size == 1) return {single_theta};
  std::vector<double> grid(b.size);
  for (std::size_t j = 0; j < b.size; ++j) {
    const double f = static_cast<double>(j) / static_cast<double>(b.size - 1);
    grid[j] = b.spacing == GridSpacing::kUniform ? b.theta_min + f * (b.theta_max - b.theta_min)
                                                 : b.theta_min * std::pow(b.theta_max / b.theta_min, f);
  }
  grid.back() = b.theta_max;  // exact end points
  return grid;
}

GridBank::GridBank(const ErrorFilterOptions& filter, const BankOptions& bank)
    : options_(bank), theta_(theta_grid(bank, filter.theta)) {
  const std::size_t m = theta_.size();
  filters_.reserve(m);
  for (double th : theta_) {
    ErrorFilterOptions o = filter;
    o.theta = th;
    filters_.emplace_back(o);
  }
  log_weight_.assign(m, -std::log(static_cast<double>(m)));
  log_posterior_ = log_weight_;
  weight_.assign(m, 1.0 / static_cast<double>(m));
  reports_.assign(m, StepReport{});
  summaries_.assign(m, FilterSummary{});
  status_ = m == 1 ? BankStatus::kSingle : BankStatus::kConverging;
  combine();
}

void GridBank::reset(double phi_a, double phi_b) {
  for (ErrorFilter& f : filters_) f.reset(phi_a, phi_b);
  uniform_weights();
  outlier_run_time_ = 0.0;
  status_ = size() == 1 ? BankStatus::kSingle : BankStatus::kConverging;
  combine();
}

void GridBank::start_from(const ErrorPrior& prior) {
  for (ErrorFilter& f : filters_) {
    FilterVec x = f.x();
    FilterMat P = f.P();
    x.segment<kNErr>(kErr) = prior.x.segment<kNErr>(kErr);
    P.block<kNErr, kNF>(kErr, 0).setZero();
    P.block<kNF, kNErr>(0, kErr).setZero();
    P.block<kNErr, kNErr>(kErr, kErr) = prior.P.block<kNErr, kNErr>(kErr, kErr);
    if (!(prior.P.diagonal().segment<kNRig>(kGA).maxCoeff() > 0.0)) {
      // A prior without the real-rig states (MODEL.md §11: saved by the 27-state filter, or
      // with filter.rig_errors off) knows nothing of them: they keep this filter's own
      // values and covariance, uncorrelated with the learnt states.
      x.segment<kNRig>(kGA) = f.x().segment<kNRig>(kGA);
      P.block<kNRig, kNF>(kGA, 0).setZero();
      P.block<kNF, kNRig>(0, kGA).setZero();
      P.block<kNRig, kNRig>(kGA, kGA) = f.P().block<kNRig, kNRig>(kGA, kGA);
    }
    f.reset(x, P);
  }
  uniform_weights();
  if (size() > 1 && prior.sigma_theta > 0.0) {
    const double step = (theta_.back() - theta_.front()) / static_cast<double>(size() - 1);
    const double s = std::max(prior.sigma_theta, step);
    for (std::size_t j = 0; j < size(); ++j) {
      const double z = (theta_[j] - prior.theta) / s;
      log_posterior_[j] = -0.5 * z * z;
    }
    mixing_from_posterior();
  }
  combine();
  status_ = settled_status();
}

void GridBank::shift_table_angles(const Eigen::Vector2d& d) {
  for (ErrorFilter& f : filters_) {
    FilterVec x = f.x();
    x(kPhiA) += d(0);
    x(kPhiB) += d(1);
    f.reset(x, f.P());
  }
  combine();
}

void GridBank::start_attitude(const Mat3& P_psi) {
  for (ErrorFilter& f : filters_) f.start_attitude(P_psi);
  combine();
}

void GridBank::remove_attitude_error(const Vec3& psi_hat) {
  for (ErrorFilter& f : filters_) f.remove_attitude_error(psi_hat);
  combine();
}

void GridBank::inflate_attitude(const Mat3& Q_psi) {
  for (ErrorFilter& f : filters_) f.inflate_attitude(Q_psi);
  combine();
}

void GridBank::restart_table_angles(double dt, double phi_a, double phi_b) {
  for (ErrorFilter& f : filters_) f.restart_table_angles(dt, phi_a, phi_b);
  combine();
}

BankReport GridBank::step(const FilterInput& in) {
  // One model at the combined estimate for every filter (it does not depend on theta).
  const bool combined = options_.linearisation == BankLinearisation::kCombined;
  if (combined && in.gyro_valid) {
    const StepModel m = build_step_model(x_, in, filter_options());
    run_filters(&m, in);
  } else if (combined && uses_single_imu_model(in)) {
    const StepModel m = build_single_imu_model(x_, in, filter_options());
    run_filters(&m, in);
  } else {
    run_filters(nullptr, in);
  }
  return finish_step(in.dt, in.gyro_valid, true);
}

void GridBank::run_filters(const StepModel* m, const FilterInput& in) {
  for_each_filter([&](std::size_t j) {
    reports_[j] = m != nullptr ? filters_[j].apply(m, in) : filters_[j].step(in);
    summarise(j);
  });
}

void GridBank::start_velocity(const Eigen::Matrix2d& P_dv) {
  for (ErrorFilter& f : filters_) f.start_velocity(P_dv);
  combine();
}

void GridBank::stop_velocity() {
  for (ErrorFilter& f : filters_) f.stop_velocity();
  combine();
}

void GridBank::remove_velocity_error(const Eigen::Vector2d& dv_hat) {
  for (ErrorFilter& f : filters_) f.remove_velocity_error(dv_hat);
  combine();
}

BankReport GridBank::update_velocity(const Eigen::Vector2d& z, double R) {
  for (std::size_t j = 0; j < size(); ++j) reports_[j] = filters_[j].update_velocity(z, R);
  return finish_update();
}

BankReport GridBank::finish_update() {
  // A measurement update is no evidence about a run of pseudo-measurement outliers: the
  // collapse timer stays where it was.
  const double outlier_run = outlier_run_time_;
  const BankReport rep = finish_step(0.0, false, false);
  outlier_run_time_ = outlier_run;
  return rep;
}

std::size_t GridBank::update_scalars(std::span<const FilterRow> H, std::span<const double> innovation, double R,
                                     double nis_gate) {
  const auto best = static_cast<std::size_t>(std::max_element(weight_.begin(), weight_.end()) - weight_.begin());
  const FilterVec x0 = x_;
  for (StepReport& r : reports_) r = StepReport{};
  // The filter of largest weight gates each row; the others take the rows it used (each
  // filter's updates depend on nothing but its own state), beside each other.
  const std::uint32_t all = (1U << H.size()) - 1U;
  const std::uint32_t used = filters_[best].update_scalars(H, innovation, x0, R, nis_gate, all, reports_[best]);
  if (used == 0U) return 0;
  for_each_filter([&](std::size_t j) {
    if (j != best) {
      filters_[j].update_scalars(H, innovation, x0, R, std::numeric_limits<double>::infinity(), used, reports_[j]);
    }
  });
  finish_update();
  return static_cast<std::size_t>(std::popcount(used));
}

BankReport GridBank::finish_step(double dt, bool pseudo_used, bool summarised) {
  BankReport rep;
  const bool reset = update_weights(rep, dt, pseudo_used);
  if (summarised && !reset) {
    combine_summaries();
  } else {
    combine();
  }
  status_ = reset ? BankStatus::kReset : settled_status();
  rep.best_index = static_cast<std::size_t>(std::max_element(weight_.begin(), weight_.end()) - weight_.begin());
  rep.best = reports_[rep.best_index];
  rep.status = status_;
  return rep;
}

bool GridBank::update_weights(BankReport& rep, double dt, bool pseudo_used) {
  if (size() == 1) return false;  // the single EKF: weight 1, exactly
  // MODEL.md §7: mu^j <- mu^j N(nu^j; 0, S^j), in log space. A step that no filter
  // explains (pseudo NIS above the gate in all) or a likelihood that is not finite
  // carries no usable evidence about theta.
  bool all_outliers = pseudo_used;
  bool finite = true;
  for (const StepReport& r : reports_) {
    finite = finite && std::isfinite(r.log_likelihood);
    const double nis = r.pseudo_variance > 0.0 ? r.pseudo_innovation * r.pseudo_innovation / r.pseudo_variance
                                               : std::numeric_limits<double>::infinity();
    all_outliers = all_outliers && !(nis <= options_.outlier_nis);
  }
  if (all_outliers || !finite) {
    rep.outlier = true;
    ++outlier_steps_;
    outlier_run_time_ += dt;
    if (outlier_run_time_ < options_.collapse_time) return false;
    collapse_reset();
    return true;
  }
  outlier_run_time_ = 0.0;
  const double alpha = options_.forgetting_time > 0.0 ? std::exp(-dt / options_.forgetting_time) : 1.0;
  for (std::size_t j = 0; j < size(); ++j) log_posterior_[j] = alpha * log_posterior_[j] + reports_[j].log_likelihood;
  mixing_from_posterior();
  return false;
}

void GridBank::mixing_from_posterior() {
  normalise_log(log_posterior_);
  // The mixing weights: the posterior with the floor (the posterior itself stays
  // unfloored for theta_posterior, which needs the log-weights near the maximum).
  log_weight_ = log_posterior_;
  if (options_.weight_floor > 0.0) {
    const double floor = std::log(options_.weight_floor);
    for (double& l : log_weight_) l = std::max(l, floor);
    normalise_log(log_weight_);
  }
  for (std::size_t j = 0; j < size(); ++j) weight_[j] = std::exp(log_weight_[j]);
}

void GridBank::collapse_reset() {
  // Every filter restarts from what the bank knows as a whole, with the prior covariance
  // added (what was learnt while no filter explained the data is suspect); the evidence
  // about theta is discarded.
  const FilterMat P = covariance() + filters_.front().initial_covariance();
  const FilterVec x = x_;
  for (ErrorFilter& f : filters_) f.reset(x, P);
  uniform_weights();
  outlier_run_time_ = 0.0;
  ++resets_;
}

void GridBank::uniform_weights() {
  std::fill(log_weight_.begin(), log_weight_.end(), -std::log(static_cast<double>(size())));
  log_posterior_ = log_weight_;
  std::fill(weight_.begin(), weight_.end(), 1.0 / static_cast<double>(size()));
}

BankStatus GridBank::settled_status() const {
  if (size() == 1) return BankStatus::kSingle;
  double s = 0.0;
  for (double w : weight_) s += w * w;
  return 1.0 / s <= options_.locked_effective_count ? BankStatus::kLocked : BankStatus::kConverging;
}

void GridBank::summarise(std::size_t j) {
  summaries_[j].variance = filters_[j].P().diagonal();
  summaries_[j].P_nav = filters_[j].P().block<7, 7>(kPsi, kPsi);
}

void GridBank::combine() {
  for (std::size_t j = 0; j < size(); ++j) summarise(j);
  combine_summaries();
}

void GridBank::combine_summaries() {
  // MODEL.md §7: x^ = sum mu^j x^j; the diagonal and the attitude block of
  // P^x = sum mu^j (P^j + d^j d^jT), d^j = x^j - x^.
  if (size() == 1) {
    x_ = filters_[0].x();
    variance_ = summaries_[0].variance;
    P_nav_ = summaries_[0].P_nav;
    return;
  }
  x_.setZero();
  for (std::size_t j = 0; j < size(); ++j) x_.noalias() += weight_[j] * filters_[j].x();
  variance_.setZero();
  P_nav_.setZero();
  for (std::size_t j = 0; j < size(); ++j) {
    const FilterVec d = filters_[j].x() - x_;
    variance_.noalias() += weight_[j] * (summaries_[j].variance + d.cwiseAbs2());
    const Eigen::Matrix<double, 7, 1> dp = d.segment<7>(kPsi);
    P_nav_.noalias() += weight_[j] * (summaries_[j].P_nav + dp * dp.transpose());
  }
}

FilterMat GridBank::covariance() const {
  if (size() == 1) return filters_[0].P();
  FilterMat P = FilterMat::Zero();
  for (std::size_t j = 0; j < size(); ++j) {
    const FilterVec d = filters_[j].x() - x_;
    P.noalias() += weight_[j] * (filters_[j].P() + d * d.transpose());
  }
  return P;
}

ThetaPosterior GridBank::theta_estimate() const {
  if (size() == 1) return ThetaPosterior{theta_[0], 0.0, false};
  return theta_posterior(theta_.data(), log_posterior_.data(), size());
}

void GridBank::fill(Estimate& e) const {
  const ThetaPosterior p = theta_estimate();
  e.theta = p.theta;
  e.sigma_theta = p.sigma_theta;
  e.bank_size = size();
  e.bank_theta.fill(0.0);
  e.bank_weights.fill(0.0);
  for (std::size_t j = 0; j < size(); ++j) {
    e.bank_theta[j] = theta_[j];
    e.bank_weights[j] = weight_[j];
  }
  e.bank_status = status_;
}

Eigen::Vector2d GridBank::table_rates(double phi_a, double phi_b, const RateReadings& j) const {
  return ErrorFilter::table_rates(model_state(), phi_a, phi_b, j, filter_options());
}

Vec3 GridBank::body_rate(double phi_a, double phi_b, const RateReadings& j) const {
  return ErrorFilter::body_rate(model_state(), phi_a, phi_b, j, filter_options());
}

}  // namespace twinspin
