#include "daemon/replay_backend.h"

#include <fmt/format.h>

namespace twinspin::daemon {

ReplaySensors::ReplaySensors(const ReplayConfig& config)
    : config_(config), reader_(config.file), pacer_(config.time_scale) {}

bool ReplaySensors::read(SyncedSample& sample, std::int64_t& stamp_ns) {
  if (!reader_.next(sample)) return false;
  stamp_ns = pacer_.wait_for(sample.t);
  return true;
}

std::string ReplaySensors::describe() const {
  return fmt::format(
      "replay of {}, {}", config_.file,
      config_.time_scale == 0.0 ? "virtual clock" : fmt::format("{:.4g}x real time", config_.time_scale));
}

}  // namespace twinspin::daemon
