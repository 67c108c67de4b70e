// Alignment of the accelerometers (MODEL.md §8): with the vehicle still and the tables
// turning, each accelerometer sees the body's specific force rotated by its table angle
// plus its bias (MODEL.md §4):
//
//   f_A = C_b_pA(phiA) f_b + da_A,   f_B = C_b_pB(phiB, delta) f_b + da_B.
//
// f_b is constant while the vehicle is still, the rotations vary, so the nine unknowns
// [f_b, da_A, da_B] are linear and — with both tables turning about different body axes
// (A about y_b, B about x_b) — all observable: each table modulates the two components of
// f_b across its axis, and the other table supplies the third. A stopped table leaves
// its bias inseparable from f_b (the fit reports it as not observable). Least squares
// with the accelerometer noise gives the covariance; pitch and roll follow from f_b.
// The normal equations are accumulated per sample (fixed size); solve() at any time.
#pragma once

#include <Eigen/Core>

#include "fusion/frames.h"

namespace twinspin {

struct AccelAlignment {
  bool ok = false;
  const char* reason = "";
  Vec3 f_ib_b = Vec3::Zero();  // m/s^2, specific force in the body frame
  Vec3 bias_a = Vec3::Zero();  // m/s^2, accelerometer biases in the sensor axes
  Vec3 bias_b = Vec3::Zero();
  Eigen::Matrix<double, 9, 9> P = Eigen::Matrix<double, 9, 9>::Zero();  // covariance of [f_b, da_A, da_B]
  Euler attitude;  // heading as given, pitch and roll from f_ib_b (rad)
  Euler sigma;     // 1-sigma of pitch and roll (heading: 0, not determined here)
  std::size_t samples = 0;
};

class AccelBiasAlignment {
 public:
  /// accel_sigma: white noise of one accelerometer sample per axis, m/s^2.
  explicit AccelBiasAlignment(double accel_sigma);

  /// One still sample: table angles (rad, from the encoders) and the two accelerometer
  /// readings (interval means; the angles at the interval's middle), delta (rad).
  void add(double phi_a, double phi_b, double delta, const Vec3& acc_a, const Vec3& acc_b);
  void reset();

  /// The fit; not ok while the unknowns are not all observable (e.g. a table stopped).
  /// heading (rad) is passed through to the attitude.
  [[nodiscard]] AccelAlignment solve(double heading) const;

 private:
  double accel_var_;
  Eigen::Matrix<double, 9, 9> AtA_ = Eigen::Matrix<double, 9, 9>::Zero();
  Eigen::Matrix<double, 9, 1> Aty_ = Eigen::Matrix<double, 9, 1>::Zero();
  std::size_t n_ = 0;
};

}  // namespace twinspin
