// The 27-state layout of MODEL.md §5: x = [phiA, phiB, x~],
// x~ = [cs(C_A) (9), eps_A (3), cs(C_B) (9), eps_B (3), delta], cs stacking column by
// column (C11, C21, C31, C12, ...). The one place that knows the offsets.
#pragma once

#include <array>
#include <string_view>

#include <Eigen/Core>

namespace twinspin::state {

inline constexpr int kPhiA = 0;
inline constexpr int kPhiB = 1;
inline constexpr int kErr = 2;     // first state of x~
inline constexpr int kCA = 2;      // 9: C_A column-stacked
inline constexpr int kEpsA = 11;   // 3
inline constexpr int kCB = 14;     // 9
inline constexpr int kEpsB = 23;   // 3
inline constexpr int kDelta = 26;  // 1
inline constexpr int kN = 27;
inline constexpr int kNErr = kN - kErr;  // 25: length of x~ and of the rows F(i,:)
// The filter carries three more states after the 27 of MODEL.md §5: the attitude error
// psi (rad, n frame) of the attitude computed from the corrected rates, C^_b_n =
// (E + [[psi]]) C_b_n, so that better estimates of past gyro errors correct the attitude
// (docs/filter.md). The GNSS-aided mode's phi^n of MODEL.md §8 are the same quantity.
inline constexpr int kPsi = 27;  // 3
// The GNSS-aided mode's horizontal velocity errors dV_E, dV_N (m/s) of the velocity
// integrated from the accelerometers (MODEL.md §8, eq. (7)); zero with zero covariance
// (inactive) while the velocity is not aided. No position states: attitude is the
// product, and GNSS velocity already makes the tilt and, under horizontal acceleration,
// the heading observable (docs/filter.md, "GNSS-aided mode").
inline constexpr int kDV = 30;  // 2
// With them, the residual bias of the mean specific force along the body axes x_b, y_b
// (m/s^2): GNSS velocity alone cannot tell it from tilt (docs/filter.md), so without it
// the filter would report a tilt sigma far below the tilt error. Active with dV.
inline constexpr int kDA = 32;  // 2
inline constexpr int kNF = 34;  // filter dimension

/// Offset of C(r, c) (0-based row and column) of a column-stacked block starting at base.
constexpr int c_index(int base, int row, int col) { return base + 3 * col + row; }

/// The states' names as used in the CSV files (DATA-FORMATS.md): phi_a, phi_b,
/// ca_11 ... ca_33 (row, column; 1-based), eps_a_x ..., cb_11 ..., eps_b_x ..., delta.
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
}  // namespace twinspin
