// Heading from a magnetometer for the alignment (MODEL.md §8: "a magnetometer is
// optional"; the MPU6050 has none, boards that have one feed it here). The body-frame
// field is levelled with the pitch and roll (C_level = R_x(pitch) R_y(roll), MODEL.md §2),
// which leaves it rotated by the heading about the vertical: m_level = R_z(psi) m_n. The
// horizontal field points to magnetic north, i.e. at the declination D east of true
// north, m_n ~ [sin D, cos D, .], so m_level ~ [sin(D - psi), cos(D - psi), .] and
// psi = D - atan2(m_level_x, m_level_y).
#pragma once

#include "fusion/frames.h"

namespace twinspin {

/// Heading (rad, from true north towards east, in (-pi, pi]) from the body-frame field
/// m_b (any unit), pitch and roll (rad) and the declination (rad, east positive). NaN
/// when the field has no horizontal part (a vertical field or a zero vector).
[[nodiscard]] double heading_from_magnetometer(const Vec3& m_b, double pitch, double roll, double declination);

}  // namespace twinspin
