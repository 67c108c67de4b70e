#include "fusion/theta_posterior.h"

#include <algorithm>
#include <cmath>

namespace twinspin {

ThetaPosterior theta_posterior(const double* theta, const double* log_weight, std::size_t n) {
  // MODEL.md §7: the moments of the discrete posterior.
  ThetaPosterior p;
  double m2 = 0.0;
  std::size_t best = 0;
  for (std::size_t j = 0; j < n; ++j) {
    const double w = std::exp(log_weight[j]);
    p.theta += w * theta[j];
    m2 += w * theta[j] * theta[j];
    if (log_weight[j] > log_weight[best]) best = j;
  }
  p.sigma_theta = std::sqrt(std::max(0.0, m2 - p.theta * p.theta));
  // The three points for the parabola: the maximum and its neighbours; at the edge of the
  // grid or next to theta = 0 (no log) the three nearest positive points on one side.
  std::size_t first = best == 0 ? 0 : best - 1;
  if (!(theta[first] > 0.0)) first = best;
  if (first + 2 >= n) first = n >= 3 ? n - 3 : 0;
  if (n < 3 || !(theta[first] > 0.0)) return p;

  // Parabola L(u) = L0 + a (u - u0) + b (u - u0)^2, u = log theta, through the three,
  // expanded about the middle one.
  auto u = [&](std::size_t j) { return std::log(theta[j]); };
  const std::size_t mid = first + 1;
  const double u0 = u(mid), um = u(first) - u0, up = u(first + 2) - u0;  // um < 0 < up
  const double Lm = log_weight[first] - log_weight[mid];
  const double Lp = log_weight[first + 2] - log_weight[mid];
  // Lm = a um + b um^2, Lp = a up + b up^2.
  const double b = (Lp / up - Lm / um) / (up - um);
  if (!(b < 0.0)) return p;  // not concave: keep the moments
  const double a = Lm / um - b * um;
  const double sigma_u = std::sqrt(-0.5 / b);
  if (!(sigma_u < std::min(-um, up))) return p;  // broad: the moments see the whole posterior
  // The vertex lies within half a step of the largest weight (it is the largest), and
  // never outside the grid.
  const double ub = u(best);
  // Half a step towards each neighbour; next to theta = 0 the step on the other side
  // mirrored; at the grid's ends the end itself.
  const double step_up = best + 1 < n ? u(best + 1) - ub : 0.0;
  double lo = ub;
  if (best > 0) lo = theta[best - 1] > 0.0 ? 0.5 * (ub + u(best - 1)) : ub - 0.5 * step_up;
  const double hi = ub + 0.5 * step_up;
  const double u_hat = std::clamp(u0 - a / (2.0 * b), lo, hi);
  p.theta = std::exp(u_hat);
  p.sigma_theta = p.theta * sigma_u;  // delta method
  p.interpolated = true;
  return p;
}

}  // namespace twinspin
