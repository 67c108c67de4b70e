// The gyro-difference model of MODEL.md §5, eqs. (2)–(6), written as one vector function.
//
// With the readings put into body axes, D = C_pA_b J_A - C~_pB_b J_B (the measured
// difference, raw readings), and the error terms
//     e(x) = C_pA_b u_A - C~_pB_b u_B + delta * [-w_y, w_x, 0],
//     u_A = C_A Jf_A + eps_A,  u_B = C_B Jf_B + eps_B,
// the residual r = e - D gives the three rows of the model:
//     phiA_dot = -r_y - G(2,:) v        (MODEL.md §5: -F(2,:) x~ + J^y - G(2,:) v)
//     phiB_dot =  r_x + G(1,:) v        (              F(1,:) x~ - J^x + G(1,:) v)
//     0        =  r_z + G(3,:) v        (pseudo-measurement F(3,:) x~ - J^z + G(3,:) v)
// so r_x = F(1,:) x~ - J^x, r_y = F(2,:) x~ - J^y, r_z = F(3,:) x~ - J^z.
//
// Jf are the readings used inside F (smoothed readings that exclude the current sample,
// MODEL.md §5 "Noisy readings inside F"), J the raw readings of the data term.
// (w_x, w_y) is the body rate seen by IMU A about x_b and by IMU B about y_b that
// multiplies delta ([[omega]] delta_bar): the literal form takes the readings as they
// are (MODEL.md F(1,25), F(2,25)); the corrected form removes the estimated errors,
// w = C_p_b (E - C)(Jf - eps), which makes the delta column bilinear in delta and C.
#pragma once

#include <Eigen/Core>

#include "fusion/frames.h"
#include "fusion/state_layout.h"

namespace twinspin {

enum class DeltaColumn { kLiteral, kCorrected };

using Mat3xN = Eigen::Matrix<double, 3, state::kN>;
using Mat3x6 = Eigen::Matrix<double, 3, 6>;

/// Readings of one interval that the model needs (rad/s, sensor axes).
struct RateReadings {
  Vec3 gyro_a = Vec3::Zero();    // raw interval means, data term
  Vec3 gyro_b = Vec3::Zero();
  Vec3 gyro_a_f = Vec3::Zero();  // readings inside F (smoothed or raw)
  Vec3 gyro_b_f = Vec3::Zero();
};

/// r = e - D at table angles (phi_a, phi_b) and the error states of x (its table-angle
/// entries are not used: the caller passes the angles of the interval midpoint).
Vec3 rate_residual(const StateVec& x, double phi_a, double phi_b, const RateReadings& j,
                   DeltaColumn mode);

/// As rate_residual, and its Jacobian dr/dx (3 x 27); the phi columns are the
/// derivatives with respect to phi_a, phi_b.
Vec3 rate_residual_jacobian(const StateVec& x, double phi_a, double phi_b, const RateReadings& j,
                            DeltaColumn mode, Mat3xN& dr_dx);

/// G(1..3,:) of MODEL.md §5: dD/dv for v = [v_A; v_B] (so r_meas = r_true - G v).
Mat3x6 noise_rows(double phi_a, double phi_b);

/// F(1..3,:) exactly as printed in MODEL.md §5 (25 columns over x~), built from the
/// readings J_A, J_B. Kept as the reference the tests check the model against.
Eigen::Matrix<double, 3, state::kNErr> printed_F_rows(double phi_a, double phi_b, const Vec3& J_a,
                                                       const Vec3& J_b);

}  // namespace twinspin
