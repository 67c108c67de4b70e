// The theta posterior of the grid bank (theta_posterior.h): moments of MODEL.md §7, and the
// parabola in log theta that interpolates between grid points.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "fusion/theta_posterior.h"

namespace twinspin {
namespace {

// Normalised log-weights of L(theta) on the grid.
template <typename F>
std::vector<double> log_weights(const std::vector<double>& grid, F L) {
  std::vector<double> l;
  double m = -1e300;
  for (double th : grid) {
    l.push_back(L(th));
    m = std::max(m, l.back());
  }
  double s = 0.0;
  for (double v : l) s += std::exp(v - m);
  for (double& v : l) v -= m + std::log(s);
  return l;
}

std::vector<double> uniform_grid(int n, double hi) {
  std::vector<double> g;
  for (int j = 0; j < n; ++j) g.push_back(hi * j / (n - 1));
  return g;
}

TEST(ThetaPosterior, GaussianInLogThetaBetweenGridPointsIsRecoveredExactly) {
  // GIVEN a log-likelihood that is a parabola in log theta, peaked between two grid points
  const std::vector<double> grid = uniform_grid(10, 3e-3);
  const double theta_true = 6e-4, sigma_u = 0.06;  // between 3.33e-4 and 6.67e-4
  const auto l = log_weights(grid, [&](double th) {
    if (th <= 0.0) return -1e6;
    const double d = std::log(th / theta_true);
    return -0.5 * d * d / (sigma_u * sigma_u);
  });
  // WHEN the posterior is formed
  const ThetaPosterior p = theta_posterior(grid.data(), l.data(), grid.size());
  // THEN its mean is theta_true, not the nearest grid point, and its sigma is theta sigma_u
  EXPECT_TRUE(p.interpolated);
  EXPECT_NEAR(p.theta, theta_true, 1e-12);
  EXPECT_NEAR(p.sigma_theta, theta_true * sigma_u, 1e-12);
  // while the moments of MODEL.md §7 lock onto the nearest grid point, 11 % off
  double moment = 0.0;
  for (std::size_t j = 0; j < grid.size(); ++j) moment += std::exp(l[j]) * grid[j];
  EXPECT_GT(std::abs(moment - theta_true) / theta_true, 0.10);
}

TEST(ThetaPosterior, BroadPosteriorKeepsTheMoments) {
  // GIVEN weights spread over many grid points (sigma_u far above the step)
  const std::vector<double> grid = uniform_grid(16, 3e-3);
  const auto l = log_weights(grid, [](double th) { return -0.5 * std::pow((th - 1.5e-3) / 1e-3, 2); });
  const ThetaPosterior p = theta_posterior(grid.data(), l.data(), grid.size());
  // THEN theta and sigma are the moments of MODEL.md §7
  double m1 = 0.0, m2 = 0.0;
  for (std::size_t j = 0; j < grid.size(); ++j) {
    m1 += std::exp(l[j]) * grid[j];
    m2 += std::exp(l[j]) * grid[j] * grid[j];
  }
  EXPECT_FALSE(p.interpolated);
  EXPECT_DOUBLE_EQ(p.theta, m1);
  EXPECT_NEAR(p.sigma_theta, std::sqrt(m2 - m1 * m1), 1e-15);
}

TEST(ThetaPosterior, PeakNextToZeroOrAtTheEndUsesOneSidedPointsAndStaysInTheGrid) {
  // GIVEN a uniform grid from 0 and posteriors Gaussian in log theta peaked at the first
  // positive point (left neighbour theta = 0) and beyond the last point
  const std::vector<double> grid = uniform_grid(8, 3e-3);
  for (double peak : {grid[1] * 1.05, 4e-3}) {
    const auto l = log_weights(grid, [&](double th) {
      if (th <= 0.0) return -1e6;
      const double d = std::log(th / peak);
      return -0.5 * d * d / (0.05 * 0.05);
    });
    const ThetaPosterior p = theta_posterior(grid.data(), l.data(), grid.size());
    // THEN it is interpolated from three positive points, with a sigma that is not zero
    EXPECT_TRUE(p.interpolated) << peak;
    EXPECT_GT(p.sigma_theta, 0.0) << peak;
    if (peak < grid.back()) {
      EXPECT_NEAR(p.theta, peak, 1e-12);  // exact for a Gaussian in log theta
    } else {
      EXPECT_DOUBLE_EQ(p.theta, grid.back());  // never beyond the grid
    }
  }
}

TEST(ThetaPosterior, FlatOrConvexLogWeightsKeepTheMoments) {
  const std::vector<double> grid = uniform_grid(6, 3e-3);
  const std::vector<double> flat(grid.size(), -std::log(6.0));
  EXPECT_FALSE(theta_posterior(grid.data(), flat.data(), grid.size()).interpolated);
  EXPECT_NEAR(theta_posterior(grid.data(), flat.data(), grid.size()).theta, 1.5e-3, 1e-15);
}

}  // namespace
}  // namespace twinspin
