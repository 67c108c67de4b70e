// Alignment of the accelerometers (MODEL.md §8): with the vehicle still and the tables
// turning, each accelerometer sees the body's specific force rotated by its table angle
// plus its bias (MODEL.md §4, §3: C_b_pB = C~_b_pB C_delta):
//
//   f_A = C_b_pA(phiA) f_b + da_A,   f_B = C~_b_pB(phiB) C_delta(delta) f_b + da_B.
//
// f_b is constant while the vehicle is still, the rotations vary, so [f_b, da_A, da_B]
// are linear and — with both tables turning about different body axes (A about y_b, B
// about x_b) — all observable: each table modulates the two components of f_b across its
// axis, and the other table supplies the third. A stopped table leaves its bias
// inseparable from f_b (the fit reports it as not observable).
//
// The assembly angle delta is a tenth unknown, and it is NOT observable here: IMU A alone
// fixes f_x, f_z (modulated by table A) and f_y + da_A^y (along its axis); IMU B fixes
// (C_delta f_b)_y, f_z and (C_delta f_b)_x + da_B^x. A change d of delta is absorbed
// exactly by f_y += d f_x, da_A^y -= d f_x, da_B^x += d f_y (to first order; the
// nonlinear family is exact too: 5 constraints on 6 unknowns), whatever the attitude.
// Nor do the gyros help while still (delta needs body rates about all three axes,
// MODEL.md §5; Earth rate moves the gyro difference by < 0.3 deg/h per deg). So delta
// keeps its prior N(delta^, sigma_delta^2) — the filter's estimate and sigma — and the
// fit carries it as an unknown with that prior: the covariance then contains the
// delta-induced error, sigma(pitch) ~ sigma_delta |roll|, sigma(da_A^y) ~ sigma_delta |f_x|,
// sigma(da_B^x) ~ sigma_delta |f_y|, and the fit is consistent for any true delta drawn
// from the prior. Roll and the other four biases are untouched. A better delta (the
// filter's, once the vehicle has moved) sharpens them: the accumulated sums do not depend
// on delta, so solve() may be called again later with the new prior.
//
// The normal equations of each IMU are accumulated per sample (fixed size, no
// allocation); solve() at any time runs Gauss-Newton on the 10 unknowns.
#pragma once

#include <numbers>

#include <Eigen/Core>

#include "fusion/frames.h"
#include "fusion/units.h"

namespace twinspin {

struct AccelAlignment {
  static constexpr int kF = 0, kBiasA = 3, kBiasB = 6, kDelta = 9, kN = 10;  // offsets in P
  bool ok = false;
  const char* reason = "";
  Vec3 f_ib_b = Vec3::Zero();  // m/s^2, specific force in the body frame
  Vec3 bias_a = Vec3::Zero();  // m/s^2, accelerometer biases in the sensor axes
  Vec3 bias_b = Vec3::Zero();
  double delta = 0.0;  // rad, table B's assembly angle (its prior: not observable here)
  /// Covariance of [f_b, da_A, da_B, delta] (m/s^2, rad), the delta prior included.
  Eigen::Matrix<double, kN, kN> P = Eigen::Matrix<double, kN, kN>::Zero();
  Euler attitude;  // heading as given, pitch and roll from f_ib_b (rad)
  Euler sigma;     // 1-sigma of pitch and roll (heading: 0, not determined here)
  std::size_t samples = 0;
};

class AccelBiasAlignment {
 public:
  /// accel_sigma: white noise of one accelerometer sample per axis, m/s^2. delta_sigma:
  /// 1-sigma of the delta prior, rad (Table 1 and ErrorFilterOptions::sigma_delta0: 1 deg;
  /// 0 = delta known exactly).
  explicit AccelBiasAlignment(double accel_sigma, double delta_sigma = kDeg);

  /// One still sample: table angles (rad, from the encoders) and the two accelerometer
  /// readings (interval means; the angles at the interval's middle). delta (rad): the
  /// current estimate of delta; the newest one is the prior mean of solve(heading).
  void add(double phi_a, double phi_b, double delta, const Vec3& acc_a, const Vec3& acc_b);
  void reset();

  /// The fit; not ok while [f_b, da_A, da_B] are not all observable (e.g. a table
  /// stopped). heading (rad) is passed through to the attitude. The delta prior is the
  /// newest delta given to add() with the constructor's sigma; the second form takes it
  /// explicitly (mean, sigma in rad).
  [[nodiscard]] AccelAlignment solve(double heading) const;
  [[nodiscard]] AccelAlignment solve(double heading, double delta_prior, double delta_sigma) const;

 private:
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  double accel_var_;
  double delta_sigma_;
  double delta_newest_ = 0.0;
  // Per IMU, the normal equations in [v, da] with v the specific force as the table sees it
  // before its rotation: f_b for A, C_delta f_b for B (independent of delta).
  Mat6 N_a_ = Mat6::Zero(), N_b_ = Mat6::Zero();
  Vec6 b_a_ = Vec6::Zero(), b_b_ = Vec6::Zero();
  std::size_t n_ = 0;
};

}  // namespace twinspin
