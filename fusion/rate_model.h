// The gyro-difference model of MODEL.md §5, eqs. (2)–(6), as one vector function.
//
// Residual r with  phiA_dot = -r_y - G(2,:) v,  phiB_dot = r_x + G(1,:) v,  0 = r_z + G(3,:) v
// (so to first order r_x = F(1,:) x~ - J^x, r_y = F(2,:) x~ - J^y, r_z = F(3,:) x~ - J^z).
//
// kCorrected (default) is the model without the thesis' linearisation: with the exact
// meaning of C (MODEL.md §5: C = E - ((E + dK) C_p_s)^-1) each IMU gives the body rate
// exactly,
//     a = C_pA_b (J_A - e_A - C_A (Jf_A - e_A) - G_A f_A) = omega + [0, phiA_dot, 0]
//     b = C~_pB_b (J_B - e_B - C_B (Jf_B - e_B) - G_B f_B) = C_delta omega + [phiB_dot, 0, 0]
// with e_A = eps_A, e_B = eps_B + tau dJ_B/dt (MODEL.md §4 biases and §11): the
// g-sensitivity J_kappa += G_kappa f_kappa, f_kappa the specific force in that IMU's frame
// (both from one body-frame force, the mean of the two (smoothed) accelerometer readings
// rotated into body axes: rate_model.cpp, CommonForce), and IMU B's time offset to first order (its row stamped t_k is
// its mean over the interval shifted by tau, J_B(t + tau) = J_B(t) + tau dJ_B/dt), with the smoothed derivative of its
// reading. G is in the filter's meaning, like C: the truth model's J = M p + eps + G_t f (p the platform rate, M = (E +
// dK) C_p_s = (E - C)^-1) gives (E - C)(J - eps) - G f = p with G = (E - C) G_t; so G_A = G_B = k E is exactly the
// body-frame common part the gyro difference cannot see (MODEL.md §11). Both terms are
// products of states and readings, so they use the F readings (errors in variables) in
// the data term as well.
// and eliminating omega with the exact rotation C_delta^T = R_z(delta):
//     r_x = b_x - (a_x + s b_y) / c,   r_y = -a_y + (s a_x + b_y) / c,   r_z = b_z - a_z,
// c = cos(delta), s = sin(delta). To first order this is F(1..3,:) x~ with the delta
// column evaluated at error-corrected rates (MODEL.md §5 notes: "Using error-corrected
// rates in that column (the bilinear delta*C terms)") and it keeps the C*eps and delta^2
// terms that the linear form drops.
// kLiteral is the linear form exactly as printed in MODEL.md (delta column from raw rates),
// with the MODEL.md §11 terms added linearly.
//
// Jf are the readings used where the readings multiply states (smoothed readings that
// exclude the current sample, MODEL.md §5 "Noisy readings inside F"), J the raw readings
// of the data term. The Jacobian's coefficients are built from Jf as well.
#pragma once

#include <Eigen/Core>

#include "fusion/frames.h"
#include "fusion/state_layout.h"

namespace twinspin {

enum class DeltaColumn { kLiteral, kCorrected };

/// Which IMU gives which body axis (MODEL.md §6). From a and b of the header,
///     omega_ib_b = [a_x, (s a_x + b_y) / c, w a_z + (1 - w) b_z]:
/// each IMU about its non-rotating axes, no table rate involved. kBothImus: w = 1/2.
/// kThesisImuB: w = 0 — IMU B's corrected rate in body axes minus the filter's table
/// rate, C_delta^T (b - [phiB_dot, 0, 0]), which works out to exactly this with w = 0.
enum class RateSource { kThesisImuB, kBothImus };

using Mat3xN = Eigen::Matrix<double, 3, state::kN>;
using Mat3x6 = Eigen::Matrix<double, 3, 6>;

/// Readings of one interval that the model needs (rad/s, sensor axes).
struct RateReadings {
  Vec3 gyro_a = Vec3::Zero();  // raw interval means, data term
  Vec3 gyro_b = Vec3::Zero();
  Vec3 gyro_a_f = Vec3::Zero();  // readings inside F (smoothed or raw)
  Vec3 gyro_b_f = Vec3::Zero();
  // MODEL.md §11: the IMUs' specific force f_kappa (m/s^2, sensor axes) for the
  // g-sensitivity and d(J_B)/dt (rad/s^2) for the time offset, smoothed like gyro_*_f.
  Vec3 accel_a_f = Vec3::Zero();
  Vec3 accel_b_f = Vec3::Zero();
  Vec3 gyro_b_dot_f = Vec3::Zero();
};

/// r = e - D at table angles (phi_a, phi_b) and the error states of x (its table-angle
/// entries are not used: the caller passes the angles of the interval midpoint).
Vec3 rate_residual(const StateVec& x, double phi_a, double phi_b, const RateReadings& j, DeltaColumn mode);

/// As rate_residual, with its Jacobian dr/dx (3 x 46; the phi columns are d/dphi_a,
/// d/dphi_b) and the noise rows G = -dr/dv for the gyro noise v = [v_A; v_B].
Vec3 rate_residual_jacobian(const StateVec& x, double phi_a, double phi_b, const RateReadings& j, DeltaColumn mode,
                            Mat3xN& dr_dx, Mat3x6& G);

/// MODEL.md §11: the g-sensitivity terms G_kappa f_kappa' of the estimate x in the filter's
/// meaning (rad/s, sensor axes), with the one specific force of both accelerometers in j
/// that the rows use (f_A' = C_b_pA f^, f_B' = C_b_pB f^).
struct GSensitivityRates {
  Vec3 a = Vec3::Zero();
  Vec3 b = Vec3::Zero();
};
GSensitivityRates g_sensitivity_rates(const StateVec& x, double phi_a, double phi_b, const RateReadings& j);

/// The corrected inertial body rate omega_ib_b (rad/s) for the readings j (MODEL.md §6).
Vec3 body_rate(const StateVec& x, double phi_a, double phi_b, const RateReadings& j, RateSource src);
/// The same with d omega / dx (3 x 46; coefficients from the F readings) and
/// d omega / dv (3 x 6): the rate error is d omega/dx (x^ - x) + d omega/dv v.
Vec3 body_rate_jacobian(const StateVec& x, double phi_a, double phi_b, const RateReadings& j, RateSource src,
                        Mat3xN& dw_dx, Mat3x6& dw_dv);

/// One IMU's corrected rate alone (MODEL.md §6, while the other IMU's rows are missing):
/// omega_ib_b = a - [0, phiA_dot, 0] from IMU A, C_delta^T (b - [phiB_dot, 0, 0]) from IMU
/// B, with that table's rate table_rate (rad/s, from the encoders). Only that IMU's
/// readings in j are used (the g-sensitivity term takes the accelerometer readings of j as
/// they are: the caller gives it the force of the IMU that is left in both frames).
Vec3 single_imu_body_rate(const StateVec& x, double phi_a, double phi_b, const RateReadings& j, bool imu_a,
                          double table_rate);
/// Its d omega/dx (3 x 46; coefficients from the F readings, delta's at the rate omega)
/// and d omega/dv (3 x 6, zero on the other IMU's noise).
void single_imu_body_rate_jacobian(const StateVec& x, double phi_a, double phi_b, const RateReadings& j, bool imu_a,
                                   const Vec3& omega, Mat3xN& dw_dx, Mat3x6& dw_dv);

/// Both of the above from one evaluation of the IMU rates (the filter step needs both).
struct RateJacobians {
  Vec3 r = Vec3::Zero();
  Mat3xN dr_dx;
  Mat3x6 G;
  Vec3 omega = Vec3::Zero();  // only with with_body_rate
  Mat3xN dw_dx;
  Mat3x6 dw_dv;
};
void rate_model_jacobians(const StateVec& x, double phi_a, double phi_b, const RateReadings& j, DeltaColumn mode,
                          RateSource src, bool with_body_rate, RateJacobians& out);

/// G(1..3,:) exactly as printed in MODEL.md §5 (the kLiteral noise rows; kCorrected
/// differs from them by terms of order delta).
Mat3x6 noise_rows(double phi_a, double phi_b);

/// F(1..3,:) exactly as printed in MODEL.md §5 (25 columns over the thesis' x~), built
/// from the readings J_A, J_B. Kept as the reference the tests check the model against.
Eigen::Matrix<double, 3, state::kNErrThesis> printed_F_rows(double phi_a, double phi_b, const Vec3& J_a,
                                                            const Vec3& J_b);

}  // namespace twinspin
