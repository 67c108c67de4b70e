// Gauss-Legendre quadrature for the interval means of the IMU readings.
//
// The 3-node rule is exact for polynomials of degree 5; on a smooth integrand its error
// over [a, b] is (b-a)^7 (3!)^4 / (7 ((6)!)^3) f^(6)(xi) = 4.96e-7 (b-a)^7 f^(6)(xi).
#pragma once

#include <array>

namespace twinspin::sim {

/// Nodes on [-1, 1] and weights of the 3-point Gauss-Legendre rule.
inline constexpr std::array<double, 3> kGauss3Nodes = {-0.7745966692414833770358531, 0.0,
                                                       0.7745966692414833770358531};  // -sqrt(3/5), 0, sqrt(3/5)
inline constexpr std::array<double, 3> kGauss3Weights = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};

/// Integral of f over [a, b] with `pieces` equal sub-intervals of the 3-point rule.
/// f(t, w) is called once per node with the node time t and its weight w (weights of one
/// call sum to b - a); it accumulates w * value itself, so any value type works.
template <class F>
void gauss3_integrate(double a, double b, int pieces, F&& f) {
  const double h = (b - a) / pieces;
  for (int p = 0; p < pieces; ++p) {
    const double lo = a + h * p;
    const double mid = lo + 0.5 * h;
    for (std::size_t i = 0; i < kGauss3Nodes.size(); ++i) {
      f(mid + 0.5 * h * kGauss3Nodes[i], 0.5 * h * kGauss3Weights[i]);
    }
  }
}

}  // namespace twinspin::sim
