#include "fusion/magnetometer_heading.h"

#include <cmath>
#include <limits>

namespace twinspin {

double heading_from_magnetometer(const Vec3& m_b, double pitch, double roll, double declination) {
  const Vec3 m_level = R_x(pitch) * R_y(roll) * m_b;
  const double horizontal = std::hypot(m_level.x(), m_level.y());
  if (!(horizontal > 1e-9 * m_b.norm()) || !m_b.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  return wrap_pi(declination - std::atan2(m_level.x(), m_level.y()));
}

}  // namespace twinspin
