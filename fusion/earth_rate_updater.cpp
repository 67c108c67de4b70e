#include "fusion/earth_rate_updater.h"

namespace twinspin {

using namespace state;

EarthRateUpdater::EarthRateUpdater(const EarthRateUpdateOptions& options, const ErrorFilterOptions& filter,
                                   double latitude, double gravity)
    : options_(options), filter_(filter), latitude_(latitude), gravity_(gravity) {}

void EarthRateUpdater::update(GridBank& bank, const FilterInput& in) {
  if (!options_.enabled) return;
  // earth_rate_update.h: at the filter's time, with the table angles of the interval's
  // middle (the readings are interval means) and the attitude integrated at that sample.
  const FilterVec& x = bank.x();
  const Eigen::Vector2d phi(x(kPhiA), x(kPhiB));
  const Eigen::Vector2d mid = phi - 0.5 * in.dt * bank.table_rates(phi(0), phi(1), in.gyro);
  const Eigen::Vector2d rates = bank.table_rates(mid(0), mid(1), in.gyro);
  const RateReadings j = still_readings(x, mid(0), mid(1), rates, in.C_b_n, latitude_, gravity_, in.gyro);
  const EarthRateMeasurement m = earth_rate_measurement(x, mid(0), mid(1), j, in.C_b_n, latitude_, in.dt, filter_);
  const std::array<double, 3> nu = {m.innovation(0), m.innovation(1), m.innovation(2)};
  const std::size_t used = bank.update_scalars(m.H, nu, 1.0, options_.nis_gate);
  counts_.used += used;
  counts_.rejected += 3 - used;
}

}  // namespace twinspin
