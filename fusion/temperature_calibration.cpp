#include "fusion/temperature_calibration.h"

#include <algorithm>
#include <cmath>

namespace twinspin {

void TemperatureRegression::add(double temperature, const Vec3& bias) {
  if (!std::isfinite(temperature) || !bias.allFinite()) return;
  const double x = temperature - t_ref_;
  n_ += 1.0;
  s_t_ += x;
  s_tt_ += x * x;
  s_b_ += bias;
  s_tb_ += x * bias;
  t_min_ = std::min(t_min_, temperature);
  t_max_ = std::max(t_max_, temperature);
}

TemperatureFit TemperatureRegression::solve(double min_span_c) const {
  TemperatureFit f;
  f.samples = static_cast<std::size_t>(n_);
  f.temp_span = n_ > 0 ? t_max_ - t_min_ : 0.0;
  if (n_ < 10 || f.temp_span < min_span_c) {
    f.reason = "the temperature did not change enough";
    return f;
  }
  // Per axis: b = c + k x, normal equations [n, sx; sx, sxx] [c; k] = [sb; sxb].
  const double det = n_ * s_tt_ - s_t_ * s_t_;
  f.k = (n_ * s_tb_ - s_t_ * s_b_) / det;
  f.offset = (s_tt_ * s_b_ - s_t_ * s_tb_) / det;
  f.ok = true;
  return f;
}

}  // namespace twinspin
