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
  if (n < 3 || best == 0 || best + 1 == n || !(theta[best - 1] > 0.0)) return p;

  // Parabola L(u) = L0 + a (u - u0) + b (u - u0)^2, u = log theta, through the maximum
  // and its neighbours.
  auto u = [&](std::size_t j) { return std::log(theta[j]); };
  const double u0 = u(best), um = u(best - 1) - u0, up = u(best + 1) - u0;  // um < 0 < up
  const double Lm = log_weight[best - 1] - log_weight[best];
  const double Lp = log_weight[best + 1] - log_weight[best];
  // Lm = a um + b um^2, Lp = a up + b up^2.
  const double b = (Lp / up - Lm / um) / (up - um);
  if (!(b < 0.0)) return p;  // not concave: keep the moments
  const double a = Lm / um - b * um;
  const double sigma_u = std::sqrt(-0.5 / b);
  const double step = std::min(-um, up);
  if (!(sigma_u < step)) return p;  // broad: the moments see the whole posterior
  const double u_hat = std::clamp(u0 - a / (2.0 * b), u0 + um, u0 + up);
  p.theta = std::exp(u_hat);
  p.sigma_theta = p.theta * sigma_u;  // delta method
  p.interpolated = true;
  return p;
}

}  // namespace twinspin
