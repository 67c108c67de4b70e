// The Earth-rate (zero-rate) update of the corrected body rate on a still vehicle
// (MODEL.md §11, "What the gyro difference cannot see, and the remedy"; docs/filter.md,
// "Earth rate while still").
//
// Still, the absolute body rate is the Earth rate, omega_ib_b = C_n_b omega_ie_n. With the
// computed attitude C^_n_b = C_n_b (E - [[psi]]) and the corrected rate omega(x) of
// rate_model.h (omega_true = omega(x) - D v, D = d omega / dv, v the gyro noise):
//     0 = h(x) - D v,   h(x) = omega(x) - C^_n_b omega_ie_n + C^_n_b [[omega_ie_n]] psi,
// per sample, H = [d omega / dx over the whole row, C^_n_b [[omega_ie_n]] at psi].
// The noise R = D R_v D^T (3 x 3) is whitened (R = L L^T: rows and innovations times L^-1)
// into three independent scalar updates. That noise is the same gyro noise the
// pseudo-measurement and the table angles see; with equal noise on every axis of an IMU
// the body rate is uncorrelated with the pseudo-measurement (each IMU's rows are
// orthogonal); the parts shared with the table angles' and psi's own process noise are
// left out (docs/filter.md, "Noise counted once": handling them exactly made psi's
// increments known while still and the tilt sigma too small for the gravity update).
#pragma once

#include <array>

#include "fusion/error_filter_options.h"
#include "fusion/frames.h"
#include "fusion/rate_model.h"
#include "fusion/state_layout.h"

namespace twinspin {

struct EarthRateUpdateOptions {
  bool enabled = true;
  /// Gate on each whitened scalar's NIS (10.8: 99.9 % for 1 dof).
  double nis_gate = 10.8;
};

/// Three whitened scalar measurements (unit noise variance each).
struct EarthRateMeasurement {
  std::array<FilterRow, 3> H;
  Vec3 innovation = Vec3::Zero();              // 0 - h(x^), whitened (dimensionless)
  Vec3 residual = Vec3::Zero();                // h(x^), rad/s, before whitening
  Eigen::Matrix<double, 3, state::kNF> H_raw;  // dh/dx before whitening
  Mat3 L = Mat3::Identity();                   // R = L L^T
};

/// The readings for the measurement: the raw ones of j in the data term and, where the
/// readings multiply states, the noise-free readings a still vehicle gives at the estimate
/// x (truth_model.h with omega_ib_b = C_n_b omega_ie_n, the table rates phi_rate, rad/s,
/// and MODEL.md §11's G f and tau dJ_B/dt; the specific force f_b = C_n_b [0, 0, g], g in
/// m/s^2) instead of j's smoothed ones. On a still vehicle these are known: smoothed
/// readings would carry noise that looks like excitation (errors in variables) and, through
/// the three rows of this update, give the states only Earth rate reaches a precision they
/// do not have (the columns of G that gravity does not reach on a level vehicle, too).
RateReadings still_readings(const FilterVec& x, double phi_a, double phi_b, const Eigen::Vector2d& phi_rate,
                            const Mat3& C_b_n, double lat, double gravity, const RateReadings& j);

/// The measurement for one filter interval of length dt (s): the filter's estimate x at
/// table angles (phi_a, phi_b) of the interval's middle, readings j, the attitude C_b_n
/// integrated at that sample, latitude lat (rad); gyro noise and rate source from o.
EarthRateMeasurement earth_rate_measurement(const FilterVec& x, double phi_a, double phi_b, const RateReadings& j,
                                            const Mat3& C_b_n, double lat, double dt, const ErrorFilterOptions& o);

/// h(x) of the header (rad/s), without linearisation, for tests.
Vec3 earth_rate_residual(const FilterVec& x, double phi_a, double phi_b, const RateReadings& j, const Mat3& C_b_n,
                         double lat, RateSource src);

}  // namespace twinspin
