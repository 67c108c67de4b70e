// The gyro bias temperature model (the thesis names temperature-driven bias
// change as its main remaining error), as a calibration table: over a run with the
// temperature changing, the estimated biases are regressed on the IMU temperature,
// eps^(t) = c + k (T(t) - T_ref), per axis; k is then applied to the readings of later
// runs (EstimatorOptions::gyro_temp_coeff_*). The bias random walk is what the regression
// cannot explain; its slope error shrinks with the temperature span.
#pragma once

#include <cstddef>

#include "fusion/frames.h"

namespace twinspin {

struct TemperatureFit {
  bool ok = false;
  const char* reason = "";
  Vec3 k = Vec3::Zero();       // rad/s/degC per axis
  Vec3 offset = Vec3::Zero();  // rad/s at T_ref
  double temp_span = 0.0;      // degC, max - min seen
  std::size_t samples = 0;
};

class TemperatureRegression {
 public:
  explicit TemperatureRegression(double temp_ref = 25.0) : t_ref_(temp_ref) {}
  /// One estimate of the three biases of one IMU at temperature T (degC).
  void add(double temperature, const Vec3& bias);
  /// Least-squares slope per axis; refused for a span under min_span_c degC.
  [[nodiscard]] TemperatureFit solve(double min_span_c = 5.0) const;

 private:
  double t_ref_;
  double n_ = 0.0, s_t_ = 0.0, s_tt_ = 0.0;
  Vec3 s_b_ = Vec3::Zero(), s_tb_ = Vec3::Zero();
  double t_min_ = 1e300, t_max_ = -1e300;
};

}  // namespace twinspin
