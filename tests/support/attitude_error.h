// Attitude errors of an estimate against the simulator's truth (rad, wrapped).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "fusion/estimate.h"
#include "sensors/truth_types.h"

namespace twinspin::testing {

/// heading, pitch, roll errors of e against t, rad.
inline std::array<double, 3> attitude_errors(const Estimate& e, const TruthRow& t) {
  return {wrap_pi(e.euler.heading - t.euler.heading), wrap_pi(e.euler.pitch - t.euler.pitch),
          wrap_pi(e.euler.roll - t.euler.roll)};
}

/// The largest of the three, rad.
inline double max_attitude_error(const Estimate& e, const TruthRow& t) {
  const std::array<double, 3> d = attitude_errors(e, t);
  return std::max({std::abs(d[0]), std::abs(d[1]), std::abs(d[2])});
}

}  // namespace twinspin::testing
