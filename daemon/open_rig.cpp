#include "daemon/open_rig.h"

#include <stdexcept>
#include <vector>

#include "daemon/emulated_motion.h"
#include "sensors/hw/emulated_hw.h"
#include "sensors/hw/open_errors.h"

namespace twinspin::daemon {

namespace {

/// Switches the scheduled faults on and off as the run's time passes them, with a log line each.
class FaultSchedule {
 public:
  FaultSchedule(hw::EmulatedHw& hw, std::vector<ScheduledFault> faults, std::shared_ptr<spdlog::logger> log)
      : hw_(hw), faults_(std::move(faults)), on_(faults_.size(), false), log_(std::move(log)) {}
  void operator()(double t) {
    for (std::size_t i = 0; i < faults_.size(); ++i) {
      const bool on = t >= faults_[i].from_s && t < faults_[i].to_s;
      if (on == on_[i]) continue;
      on_[i] = on;
      hw_.set_fault(faults_[i].name, on);
      log_->warn("emulated fault {} {} at {:.3f} s", faults_[i].name, on ? "on" : "off", t);
    }
  }

 private:
  hw::EmulatedHw& hw_;
  std::vector<ScheduledFault> faults_;
  std::vector<bool> on_;
  std::shared_ptr<spdlog::logger> log_;
};

}  // namespace

std::shared_ptr<RigHardware> open_rig(const DaemonConfig& c, std::shared_ptr<spdlog::logger> log) {
  RigSetup setup;
  setup.rig = c.rig;
  setup.laws = c.tables;
  setup.drive_tables = c.motor != MotorBackendKind::kNone;
  if (c.sensors == SensorBackendKind::kHardware) {
    std::unique_ptr<hw::HwBackend> hw;
    try {
      hw = hw::open_rig(c.rig.hardware);
    } catch (const std::exception& e) {
      throw std::runtime_error(hw::explain_open_failure(e));
    }
    return std::make_shared<RigHardware>(std::move(hw), std::move(setup), std::move(log));
  }
  setup.emulated = true;
  setup.time_scale = c.sim.time_scale;
  setup.duration_s = c.sim.options.duration;
  hw::EmulatedHwOptions o;
  o.table_start_rad = c.emulated.table_start;
  o.motion = std::make_shared<SimulatedMotion>(c.sim.options);
  auto hw = std::make_unique<hw::EmulatedHw>(c.rig.hardware, std::move(o));
  if (!c.emulated.faults.empty()) setup.before_step = FaultSchedule(*hw, c.emulated.faults, log);
  return std::make_shared<RigHardware>(std::move(hw), std::move(setup), std::move(log));
}

}  // namespace twinspin::daemon
