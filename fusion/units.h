// Unit conversions, in one place. SI inside (rad, rad/s, m/s^2, s): multiply a value given in
// the named unit to get SI, divide an SI value by it to print in that unit. Degrees, °/h and
// g appear only in YAML and in what people read (STYLE.md, "Units").
#pragma once

#include <numbers>

namespace twinspin {

inline constexpr double kDeg = std::numbers::pi / 180.0;  // rad per degree
inline constexpr double kArcmin = kDeg / 60.0;            // rad per arcminute
inline constexpr double kHour = 3600.0;                   // s per hour
inline constexpr double kDph = kDeg / kHour;              // rad/s per degree/hour
/// Standard gravity g_n, m/s^2: the "g" of accelerometer data sheets (MPU6050 product
/// specification §6.2 quotes LSB/g) and of ranges such as ±2 g.
inline constexpr double kStandardGravity = 9.80665;
/// 1 deg/s/g in rad/s per m/s^2: the unit of gyro g-sensitivity in data sheets.
inline constexpr double kDpsPerG = kDeg / kStandardGravity;

}  // namespace twinspin
