// The state layout: the 27 states of MODEL.md §5, x = [phiA, phiB, x~],
// x~ = [cs(C_A) (9), eps_A (3), cs(C_B) (9), eps_B (3), delta, cs(G_A) (9), cs(G_B) (9), tau],
// cs stacking column by column (C11, C21, C31, C12, ...), extended by the real-rig errors
// of MODEL.md §11 (the gyros' g-sensitivity G_A, G_B and IMU B's time offset tau). The
// one place that knows the offsets.
#pragma once

#include <array>
#include <string_view>

#include <Eigen/Core>

namespace twinspin::state {

inline constexpr int kPhiA = 0;
inline constexpr int kPhiB = 1;
inline constexpr int kErr = 2;                       // first state of x~
inline constexpr int kCA = 2;                        // 9: C_A column-stacked
inline constexpr int kEpsA = 11;                     // 3
inline constexpr int kCB = 14;                       // 9
inline constexpr int kEpsB = 23;                     // 3
inline constexpr int kDelta = 26;                    // 1
inline constexpr int kNThesis = 27;                  // the states of MODEL.md §5
inline constexpr int kNErrThesis = kNThesis - kErr;  // 25: length of the printed rows F(i,:)
// MODEL.md §11: J_kappa += G_kappa f_kappa, G_kappa in rad/s per m/s^2 (row: gyro sensor
// axis, column: specific-force axis; in the filter's meaning (E - C) G like C,
// fusion/rate_model.h), column-stacked; and IMU B's time offset tau (s,
// positive when IMU B's data is later than its stamp says). Constants. Zero with zero
// covariance (inactive) when the filter runs the thesis' 27-state model.
inline constexpr int kGA = 27;               // 9
inline constexpr int kGB = 36;               // 9
inline constexpr int kTau = 45;              // 1
inline constexpr int kN = 46;                // the model's states (the rate model's x)
inline constexpr int kNErr = kN - kErr;      // 44: the error states x~
inline constexpr int kNRig = kN - kNThesis;  // 19: the real-rig states kGA .. kTau
// The filter carries three more states after the model's: the attitude error
// psi (rad, n frame) of the attitude computed from the corrected rates, C^_b_n =
// (E + [[psi]]) C_b_n, so that better estimates of past gyro errors correct the attitude
// (docs/filter.md). The GNSS-aided mode's phi^n of MODEL.md §8 are the same quantity.
inline constexpr int kPsi = kN;  // 3
// The GNSS-aided mode's horizontal velocity errors dV_E, dV_N (m/s) of the velocity
// integrated from the accelerometers (MODEL.md §8, eq. (7)); zero with zero covariance
// (inactive) while the velocity is not aided. No position states: attitude is the
// product, and GNSS velocity already makes the tilt and, under horizontal acceleration,
// the heading observable (docs/filter.md, "GNSS-aided mode").
inline constexpr int kDV = kPsi + 3;  // 2
// With them, the residual bias of the mean specific force along the body axes x_b, y_b
// (m/s^2): GNSS velocity alone cannot tell it from tilt (docs/filter.md), so without it
// the filter would report a tilt sigma far below the tilt error. Active with dV.
inline constexpr int kDA = kDV + 2;  // 2
inline constexpr int kNF = kDA + 2;  // filter dimension (53)

/// Offset of C(r, c) (0-based row and column) of a column-stacked block starting at base.
constexpr int c_index(int base, int row, int col) { return base + 3 * col + row; }

/// The states' names as used in the CSV files (DATA-FORMATS.md): phi_a, phi_b,
/// ca_11 ... ca_33 (row, column; 1-based), eps_a_x ..., cb_11 ..., eps_b_x ..., delta,
/// gs_a_11 ... gs_a_33, gs_b_11 ... gs_b_33 (row, column; 1-based), tau_b.
const std::array<std::string_view, kN>& names();

}  // namespace twinspin::state

namespace twinspin {
using StateVec = Eigen::Matrix<double, state::kN, 1>;
using StateMat = Eigen::Matrix<double, state::kN, state::kN>;
using ErrRow = Eigen::Matrix<double, 1, state::kNErr>;
using StateRow = Eigen::Matrix<double, 1, state::kN>;
using FilterVec = Eigen::Matrix<double, state::kNF, 1>;
using FilterMat = Eigen::Matrix<double, state::kNF, state::kNF>;
using FilterRow = Eigen::Matrix<double, 1, state::kNF>;

/// The states that can be non-zero in a filter's covariance: up to two index ranges
/// [begin[i], end[i]), in increasing order (ErrorFilter::live()).
struct LiveStates {
  std::array<int, 2> begin{};
  std::array<int, 2> end{};
  int n = 0;
};
}  // namespace twinspin
