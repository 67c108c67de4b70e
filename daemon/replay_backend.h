// A samples CSV (DATA-FORMATS.md) as the sensor backend.
#pragma once

#include "daemon/backends.h"
#include "daemon/config.h"
#include "daemon/pacer.h"
#include "sensors/csv/samples_csv.h"
#include "twinspin.h"  // BACKEND_*

namespace twinspin::daemon {

class ReplaySensors final : public SensorBackend {
 public:
  explicit ReplaySensors(const ReplayConfig& config);
  bool read(SyncedSample& sample, std::int64_t& stamp_ns) override;
  [[nodiscard]] bool virtual_clock() const override { return pacer_.virtual_clock(); }
  [[nodiscard]] SensorCounters counters() const override { return {}; }
  [[nodiscard]] std::string describe() const override;
  [[nodiscard]] std::uint8_t kind() const override { return twinspin_bus_BACKEND_REPLAY; }

 private:
  ReplayConfig config_;
  csv::SamplesReader reader_;
  Pacer pacer_;
};

}  // namespace twinspin::daemon
