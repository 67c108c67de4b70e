#include "fusion/encoder_calibration.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "fusion/frames.h"

namespace twinspin {

EncoderCalibrator::EncoderCalibrator(const EncoderCalibrationOptions& o) : options_(o) {
  if (o.harmonics < 1 || o.harmonics > kMaxCalibrationHarmonics)
    throw std::invalid_argument("encoder calibration: harmonics must be 1..8");
  if (o.trend_degree < 0 || o.trend_degree > kMaxTrendDegree)
    throw std::invalid_argument("encoder calibration: trend_degree must be 0..10");
  if (!(o.duration > 0.0) || !std::isfinite(o.duration))
    throw std::invalid_argument("encoder calibration: duration must be > 0 s");
  cols_ = o.trend_degree + 1 + 2 * o.harmonics;
}

bool EncoderCalibrator::add(double t, double axis_rate_mean, double encoder) {
  if (!std::isfinite(t) || !std::isfinite(axis_rate_mean) || !std::isfinite(encoder)) return false;
  if (n_ == 0) {
    t0_ = t_prev_ = t;
    e_prev_ = e_unwrapped_ = e_start_ = encoder;
  } else {
    if (!(t > t_prev_) || t - t0_ > options_.duration) return false;
    integral_ += axis_rate_mean * (t - t_prev_);  // interval means: exact increments
    e_unwrapped_ += wrap_pi(encoder - e_prev_);
    e_prev_ = encoder;
    t_prev_ = t;
  }
  // Row: Legendre P_0..P_D of tau in [-1, 1] (Bonnet's recursion), cos k e, sin k e.
  Row a = Row::Zero();
  const double tau = 2.0 * (t - t0_) / options_.duration - 1.0;
  a(0) = 1.0;
  if (options_.trend_degree >= 1) a(1) = tau;
  for (int n = 1; n < options_.trend_degree; ++n) a(n + 1) = ((2 * n + 1) * tau * a(n) - n * a(n - 1)) / (n + 1);
  const int h0 = options_.trend_degree + 1;
  for (int k = 1; k <= options_.harmonics; ++k) {
    a(h0 + 2 * (k - 1)) = std::cos(k * encoder);
    a(h0 + 2 * (k - 1) + 1) = std::sin(k * encoder);
  }
  const double y = (e_unwrapped_ - e_start_) - integral_;
  AtA_.selfadjointView<Eigen::Lower>().rankUpdate(a);
  Aty_ += y * a;
  yty_ += y * y;
  ++n_;
  return true;
}

EncoderCalibrationResult EncoderCalibrator::solve() const {
  EncoderCalibrationResult r;
  r.samples = n_;
  r.revolutions = std::abs(e_unwrapped_ - e_start_) / (2.0 * std::numbers::pi);
  if (n_ < static_cast<std::size_t>(4 * cols_)) {
    r.reason = "too few samples";
    return r;
  }
  if (r.revolutions < options_.min_revolutions) {
    r.reason = "the table turned too little";
    return r;
  }
  const Eigen::MatrixXd N = AtA_.topLeftCorner(cols_, cols_).selfadjointView<Eigen::Lower>();
  const Eigen::VectorXd b = Aty_.head(cols_);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(N);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) {
    r.reason = "singular fit (constant table angle?)";
    return r;
  }
  const Eigen::VectorXd x = ldlt.solve(b);
  const double rss = yty_ - 2.0 * x.dot(b) + x.dot(N * x);
  r.residual_rms = std::sqrt(std::max(0.0, rss) / static_cast<double>(n_));
  const int h0 = options_.trend_degree + 1;
  for (int k = 1; k <= options_.harmonics; ++k) {
    r.harmonics.push_back(EncoderHarmonic{k, x(h0 + 2 * (k - 1)), x(h0 + 2 * (k - 1) + 1)});
  }
  r.ok = true;
  return r;
}

}  // namespace twinspin
