#include "fusion/earth.h"

#include <cmath>

namespace twinspin::earth {

double meridian_radius(double lat) {
  const double s = std::sin(lat);
  const double w = 1.0 - kE2 * s * s;
  return kA * (1.0 - kE2) / (w * std::sqrt(w));
}

double prime_vertical_radius(double lat) {
  const double s = std::sin(lat);
  return kA / std::sqrt(1.0 - kE2 * s * s);
}

double normal_gravity(double lat, double h) {
  const double s2 = std::sin(lat) * std::sin(lat);
  const double g0 = kGammaE * (1.0 + kSomiglianaK * s2) / std::sqrt(1.0 - kE2 * s2);
  // Free-air correction to second order (NIMA TR8350.2, eq. 4-3).
  const double m = kOmega * kOmega * kA * kA * (kA * (1.0 - kF)) / kGm;
  return g0 * (1.0 - 2.0 / kA * (1.0 + kF + m - 2.0 * kF * s2) * h + 3.0 * h * h / (kA * kA));
}

Vec3 gravity_n(double lat, double h) { return Vec3(0.0, 0.0, -normal_gravity(lat, h)); }

Vec3 omega_ie_n(double lat) { return Vec3(0.0, kOmega * std::cos(lat), kOmega * std::sin(lat)); }

Vec3 omega_en_n(double lat, double h, const Vec3& v_n) {
  const double r_phi = meridian_radius(lat) + h;
  const double r_lambda = prime_vertical_radius(lat) + h;
  return Vec3(-v_n.y() / r_phi, v_n.x() / r_lambda, v_n.x() * std::tan(lat) / r_lambda);
}

}  // namespace twinspin::earth
