// The posterior of the bias drift intensity theta from the grid bank's weights
// (MODEL.md §7). The weights sample the likelihood of theta on the grid; the moments
// theta^ = sum mu^j theta^j, P^theta = sum mu^j (theta^j)^2 - theta^2 of MODEL.md §7
// lock onto the nearest grid point once the weights concentrate (up to half a grid step
// off when theta lies between two points). The log-likelihood of an intensity is skewed
// in theta but close to a parabola in u = log theta (on the paper scenario a parabola
// through three grid points predicts the fourth to 1 nat in 40): the parabola through
// the maximum and its two neighbours gives the mean (vertex) and variance (-1 / second
// derivative) of a Gaussian posterior in u, i.e. interpolates between grid points, on
// any spacing. That estimate replaces the moments when the posterior is concentrated
// (sigma_u below the smaller step of the three points). At an end of the grid, or next
// to theta = 0 where log theta does not exist, the three nearest positive points on one
// side are used; the estimate stays within half a step of the largest weight and never
// leaves the grid.
#pragma once

#include <cstddef>

namespace twinspin {

struct ThetaPosterior {
  double theta = 0.0;         // rad/s^2/sqrt(Hz)
  double sigma_theta = 0.0;   // 1-sigma
  bool interpolated = false;  // from the parabola, not the moments
};

/// theta[0..n) increasing grid points (>= 0), log_weight[0..n) normalised log-weights.
ThetaPosterior theta_posterior(const double* theta, const double* log_weight, std::size_t n);

}  // namespace twinspin
