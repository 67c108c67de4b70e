// WGS-84 Earth model (MODEL.md §2): constants, radii of curvature, normal gravity
// (Somigliana with the free-air height correction), Earth and transport rates in ENU.
#pragma once

#include "fusion/frames.h"

namespace twinspin::earth {

inline constexpr double kA = 6378137.0;            // semi-major axis, m
inline constexpr double kF = 1.0 / 298.257223563;  // flattening
inline constexpr double kE2 = kF * (2.0 - kF);     // first eccentricity squared
inline constexpr double kOmega = 7.292115e-5;      // Earth rate, rad/s
inline constexpr double kGm = 3.986004418e14;      // m^3/s^2
inline constexpr double kGammaE = 9.7803253359;    // normal gravity at the equator, m/s^2
inline constexpr double kSomiglianaK = 0.00193185265241;

/// Meridian radius of curvature R_phi (north-south), m.
double meridian_radius(double lat);
/// Prime-vertical radius of curvature R_lambda (east-west), m.
double prime_vertical_radius(double lat);
/// Magnitude of normal gravity at geodetic latitude lat (rad) and height h (m), m/s^2.
double normal_gravity(double lat, double h);
/// Gravity vector in ENU: [0, 0, -g].
Vec3 gravity_n(double lat, double h);
/// omega_ie_n: Earth rate resolved in ENU, rad/s.
Vec3 omega_ie_n(double lat);
/// omega_en_n: transport rate in ENU for velocity v_n = [v_e, v_n, v_u] (m/s), rad/s.
Vec3 omega_en_n(double lat, double h, const Vec3& v_n);

}  // namespace twinspin::earth
