#include "sensors/sim/gnss_simulator.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "fusion/earth.h"

namespace twinspin::sim {

namespace {
void require(bool ok, const std::string& field, const std::string& why) {
  if (!ok) throw std::invalid_argument("gnss." + field + ": " + why);
}
}  // namespace

void validate(const GnssOptions& o) {
  require(std::isfinite(o.rate_hz) && o.rate_hz >= 0.0 && o.rate_hz <= 100.0, "rate_hz", "must be in [0, 100] Hz");
  require(o.sigma_v >= 0.0, "sigma_v", "must be >= 0 m/s");
  require(o.sigma_p >= 0.0 && o.sigma_h >= 0.0, "sigma_p", "must be >= 0 m");
  require(o.position_tau > 0.0, "position_tau", "must be > 0 s");
  for (const auto& [a, b] : o.outages) require(a < b, "outages", "each outage needs start < end");
  require(o.outlier_probability >= 0.0 && o.outlier_probability <= 1.0, "outlier_probability", "must be in [0, 1]");
}

GnssSimulator::GnssSimulator(const GnssOptions& options, std::uint64_t seed)
    : options_(options), rng_(seed, NoiseSource::kGnss) {
  validate(options_);
}

bool GnssSimulator::sample(double t, const Position& p, const Vec3& v_n, GnssFix& fix) {
  if (options_.rate_hz <= 0.0) return false;
  if (!started_) {
    next_t_ = std::ceil(t * options_.rate_hz) / options_.rate_hz;
    pos_err_ =
        Vec3(options_.sigma_p * rng_.normal(), options_.sigma_p * rng_.normal(), options_.sigma_h * rng_.normal());
    last_t_ = t;
    started_ = true;
  }
  if (t + 1e-9 < next_t_) return false;
  next_t_ += 1.0 / options_.rate_hz;
  // Gauss–Markov position error, exact discretisation over the time since the last fix.
  const double a = std::exp(-(t - last_t_) / options_.position_tau);
  const double q = std::sqrt(1.0 - a * a);
  pos_err_ = a * pos_err_ + q * Vec3(options_.sigma_p * rng_.normal(), options_.sigma_p * rng_.normal(),
                                     options_.sigma_h * rng_.normal());
  last_t_ = t;
  const Vec3 v_noise = options_.sigma_v * rng_.normal3();
  const bool outlier = rng_.uniform() < options_.outlier_probability;
  const Vec3 out_v = outlier ? Vec3(options_.outlier_sigma_v * rng_.normal3()) : Vec3::Zero();
  const Vec3 out_p = outlier ? Vec3(options_.outlier_sigma_p * rng_.normal3()) : Vec3::Zero();
  for (const auto& [start, end] : options_.outages)
    if (t >= start && t < end) return false;  // the draws above keep later fixes independent of outages
  const Vec3 e = pos_err_ + out_p;            // m, ENU
  fix.t = t;
  fix.lat = p.lat + e.y() / (earth::meridian_radius(p.lat) + p.h);
  fix.lon = p.lon + e.x() / ((earth::prime_vertical_radius(p.lat) + p.h) * std::cos(p.lat));
  fix.h = p.h + e.z();
  fix.v_n = v_n + v_noise + out_v;
  fix.sigma_v = options_.sigma_v;
  fix.sigma_p = options_.sigma_p;
  ++fixes_;
  outliers_ += outlier ? 1 : 0;
  return true;
}

}  // namespace twinspin::sim
