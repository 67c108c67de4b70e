#include "daemon/sim_backend.h"

#include <limits>

#include <fmt/format.h>

namespace twinspin::daemon {

SimRig::SimRig(const SimConfig& config) : config_(config), sim_(config.options) {}

void SimRig::request_laws(const motor::ModulationLaw& a, const motor::ModulationLaw& b) {
  const std::lock_guard lock(laws_mutex_);
  pending_a_ = a;
  pending_b_ = b;
  laws_pending_.store(true);
}

void SimRig::apply_laws() {
  if (!laws_pending_.load()) return;
  const std::lock_guard lock(laws_mutex_);
  sim_.set_table_laws(pending_a_, pending_b_);
  laws_pending_.store(false);
}

SimSensors::SimSensors(std::shared_ptr<SimRig> rig)
    : rig_(std::move(rig)),
      pacer_(rig_->config().time_scale),
      receiver_(rig_->config().gnss, rig_->config().options.seed + 100) {}

bool SimSensors::gnss(GnssFix& fix) {
  if (!fix_ready_) return false;
  fix = fix_;
  fix_ready_ = false;
  return true;
}

bool SimSensors::read(SyncedSample& sample, std::int64_t& stamp_ns) {
  sim::RigSimulator& sim = rig_->simulator();
  const bool run = rig_->tables_requested.load();
  sim.set_tables_running(run);
  rig_->tables_running.store(run);
  rig_->apply_laws();
  if (!sim.next(sample, truth_, rates_)) return false;
  fix_ready_ = rig_->config().gnss.rate_hz > 0.0 &&
               receiver_.sample(sample.t, rates_.position, truth_.v_n.value_or(Vec3::Zero()), fix_);
  for (const ImuDropout& d : rig_->config().dropouts) {
    if (sample.t < d.from || sample.t >= d.from + d.duration) continue;
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    if (d.imu == 'a') {
      sample.valid_a = false;
      sample.gyro_a = sample.acc_a = Vec3::Constant(nan);
    } else {
      sample.valid_b = false;
      sample.gyro_b = sample.acc_b = Vec3::Constant(nan);
    }
  }
  stamp_ns = pacer_.wait_for(sample.t);
  return true;
}

std::string SimSensors::describe() const {
  const auto& c = rig_->config();
  return fmt::format("simulator: {} scenario, {:.6g} Hz, {:.6g} s, {}", sim::to_string(c.options.profile.kind),
                     c.options.rate_hz, c.options.duration,
                     c.time_scale == 0.0 ? "virtual clock" : fmt::format("{:.4g}x real time", c.time_scale));
}

}  // namespace twinspin::daemon
