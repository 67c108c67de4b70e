#include "fusion/stillness_detector.h"

#include <algorithm>
#include <cmath>

namespace twinspin {

void StillnessDetector::reset() {
  window_ = RingBuffer<Entry, kMaxWindow>{};
  sum_w2_.setZero();
  sum_f_.setZero();
  sum_f2_.setZero();
}

Stillness StillnessDetector::add(double dt, const Vec3& w, const Vec3& f, double g, double rate_uncertainty) {
  // A sample that cannot be judged (NaN or inf in it, no valid interval) ends the still
  // period: it would stay in the running sums after leaving the window and make every
  // later verdict NaN. The window starts again with the next good sample.
  if (!(dt > 0.0) || !std::isfinite(dt) || !w.allFinite() || !f.allFinite() || !std::isfinite(g) ||
      !std::isfinite(rate_uncertainty)) {
    reset();
    return Stillness{};
  }
  const auto n_window = static_cast<std::size_t>(
      std::clamp(std::round(options_.window / std::max(dt, 1e-6)), 2.0, static_cast<double>(kMaxWindow)));
  // Running sums over the window: drop what leaves it (the oldest when full).
  while (window_.size() >= n_window) {
    const Entry& old = window_[0];
    sum_w2_ -= old.w.cwiseAbs2();
    sum_f_ -= old.f;
    sum_f2_ -= old.f.cwiseAbs2();
    window_.pop_oldest();
  }
  window_.push(Entry{w, f});
  sum_w2_ += w.cwiseAbs2();
  sum_f_ += f;
  sum_f2_ += f.cwiseAbs2();

  Stillness r;
  const auto n = static_cast<double>(window_.size());
  r.window_full = window_.size() >= n_window;
  r.rate_rms = std::sqrt(std::max(0.0, sum_w2_.sum()) / (3.0 * n));
  const Vec3 mean_f = sum_f_ / n;
  const Vec3 var_f = (sum_f2_ / n - mean_f.cwiseAbs2()).cwiseMax(0.0);
  r.force_std = std::sqrt(var_f.maxCoeff());
  r.gravity_error = mean_f.norm() - g;
  const double rate_sigma = std::hypot(options_.rate_density / std::sqrt(dt), rate_uncertainty);
  r.rate_sigma = rate_sigma;
  const double force_sigma = options_.force_density / std::sqrt(dt);
  r.still = r.window_full && r.rate_rms < options_.margin * rate_sigma && r.force_std < options_.margin * force_sigma &&
            std::abs(r.gravity_error) < options_.gravity_tolerance;
  return r;
}

}  // namespace twinspin
