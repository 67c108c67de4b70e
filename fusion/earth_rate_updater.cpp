#include "fusion/earth_rate_updater.h"

namespace twinspin {

using namespace state;

EarthRateUpdater::EarthRateUpdater(const EarthRateUpdateOptions& options, const ErrorFilterOptions& filter,
                                   double latitude, double gravity)
    : options_(options), filter_(filter), latitude_(latitude), gravity_(gravity) {}

void EarthRateUpdater::update(GridBank& bank, const FilterInput& in) {
  if (!options_.enabled) return;
  const EarthRateMeasurement m = measurement(bank.x(), in);
  const std::array<double, 3> nu = {m.innovation(0), m.innovation(1), m.innovation(2)};
  const std::size_t used = bank.update_scalars(m.H, nu, 1.0, options_.nis_gate);
  counts_.used += used;
  counts_.rejected += 3 - used;
}

EarthRateMeasurement EarthRateUpdater::measurement(const FilterVec& x, const FilterInput& in) const {
  // earth_rate_update.h: at the filter's time, with the table angles of the interval's
  // middle (the readings are interval means) and the attitude integrated at that sample;
  // the table rates of the estimate x (GridBank::table_rates of the combined estimate).
  const StateVec xm = x.head<kN>();
  auto table_rates = [&](double phi_a, double phi_b) {
    return ErrorFilter::table_rates(xm, phi_a, phi_b, in.gyro, filter_);
  };
  const Eigen::Vector2d phi(x(kPhiA), x(kPhiB));
  const Eigen::Vector2d mid = phi - 0.5 * in.dt * table_rates(phi(0), phi(1));
  const Eigen::Vector2d rates = table_rates(mid(0), mid(1));
  const RateReadings j = still_readings(x, mid(0), mid(1), rates, in.C_b_n, latitude_, gravity_, in.gyro);
  return earth_rate_measurement(x, mid(0), mid(1), j, in.C_b_n, latitude_, in.dt, filter_);
}

}  // namespace twinspin
