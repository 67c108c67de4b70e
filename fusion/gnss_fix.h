// A GNSS fix (DATA-FORMATS.md, *.gnss.csv): position and velocity with their reported
// accuracy, the input of the GNSS-aided mode (MODEL.md §8).
#pragma once

#include <limits>

#include "fusion/frames.h"

namespace twinspin {

struct GnssFix {
  double t = 0.0;           // s, on the samples' time base
  double lat = 0.0;         // rad
  double lon = 0.0;         // rad
  double h = 0.0;           // m
  Vec3 v_n = Vec3::Zero();  // m/s, ENU
  /// Reported 1-sigma of each velocity component (m/s) and of the horizontal position (m);
  /// NaN when the receiver does not say.
  double sigma_v = std::numeric_limits<double>::quiet_NaN();
  double sigma_p = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace twinspin
