// Simulated GNSS fixes (the input of the GNSS-aided mode, MODEL.md §8) from the rig
// simulator's true position and velocity: white velocity noise, a first-order
// Gauss–Markov horizontal position error (receivers' errors wander over minutes), outages
// (no fixes) and outliers (a rare large error in one fix).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "fusion/gnss_fix.h"
#include "sensors/sim/kinematics.h"
#include "sensors/sim/normal_stream.h"

namespace twinspin::sim {

struct GnssOptions {
  double rate_hz = 0.0;                            // fixes per second; 0 = no GNSS
  double sigma_v = 0.05;                           // m/s per component, white
  double sigma_p = 2.0;                            // m horizontal per axis, Gauss–Markov
  double sigma_h = 4.0;                            // m vertical, Gauss–Markov
  double position_tau = 60.0;                      // s, correlation time of the position error
  std::vector<std::pair<double, double>> outages;  // [start, end) s without fixes
  double outlier_probability = 0.0;                // per fix
  double outlier_sigma_v = 5.0;                    // m/s per component added to an outlier
  double outlier_sigma_p = 50.0;                   // m per axis added to an outlier
};

/// Checks the options; throws std::invalid_argument naming the bad field ("gnss.<name>").
void validate(const GnssOptions& o);

class GnssSimulator {
 public:
  GnssSimulator(const GnssOptions& options, std::uint64_t seed);

  /// Called with every rig sample (time t, true position and ENU velocity at t); true
  /// when a fix falls at this sample (the first sample at or after each multiple of
  /// 1 / rate_hz), written to fix. Outliers are counted in outliers().
  bool sample(double t, const Position& p, const Vec3& v_n, GnssFix& fix);

  [[nodiscard]] std::uint64_t fixes() const { return fixes_; }
  [[nodiscard]] std::uint64_t outliers() const { return outliers_; }

 private:
  GnssOptions options_;
  NormalStream rng_;
  double next_t_ = 0.0;
  double last_t_ = -1.0;
  Vec3 pos_err_ = Vec3::Zero();  // m, ENU
  bool started_ = false;
  std::uint64_t fixes_ = 0, outliers_ = 0;
};

}  // namespace twinspin::sim
