// The rig simulator as the daemon's sensor and motor backend. Both halves share one
// RigSimulator: the motor half only posts stop/start requests (atomics) and law changes
// (under a mutex, rare), the sensor half applies them before producing the next row, so
// only the sensor thread touches the simulator.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <vector>

#include "daemon/backends.h"
#include "daemon/config.h"
#include "daemon/pacer.h"
#include "sensors/sim/gnss_simulator.h"
#include "sensors/sim/rig_simulator.h"
#include "twinspin.h"  // BACKEND_*

namespace twinspin::daemon {

class SimRig {
 public:
  explicit SimRig(const SimConfig& config);
  sim::RigSimulator& simulator() { return sim_; }
  [[nodiscard]] const SimConfig& config() const { return config_; }
  std::atomic<bool> tables_requested{true};
  std::atomic<bool> tables_running{true};  // as applied by the sensor half
  /// The motor half asks for new table laws (applied at the next row).
  void request_laws(const motor::ModulationLaw& a, const motor::ModulationLaw& b);
  /// The sensor half: applies a pending law change to the simulator.
  void apply_laws();

 private:
  std::mutex laws_mutex_;
  std::atomic<bool> laws_pending_{false};
  motor::ModulationLaw pending_a_, pending_b_;
  SimConfig config_;
  sim::RigSimulator sim_;
};

class SimSensors final : public SensorBackend {
 public:
  explicit SimSensors(std::shared_ptr<SimRig> rig);
  bool read(SyncedSample& sample, std::int64_t& stamp_ns) override;
  /// The simulated receiver (sim.gnss_*): a fix at the last sample's time.
  bool gnss(GnssFix& fix) override;
  [[nodiscard]] bool virtual_clock() const override { return pacer_.virtual_clock(); }
  [[nodiscard]] SensorCounters counters() const override { return {}; }
  [[nodiscard]] std::string describe() const override;
  [[nodiscard]] std::uint8_t kind() const override { return twinspin_bus_BACKEND_SIMULATOR; }

 private:
  std::shared_ptr<SimRig> rig_;
  Pacer pacer_;
  TruthRow truth_;
  sim::TruthRates rates_;
  sim::GnssSimulator receiver_;
  bool fix_ready_ = false;
  GnssFix fix_;
};

class SimMotor final : public MotorBackend {
 public:
  explicit SimMotor(std::shared_ptr<SimRig> rig) : rig_(std::move(rig)) {}
  void drive(double /*phi_a*/, double /*rate_a*/, double /*phi_b*/, double /*rate_b*/) override {
  }  // the simulated tables follow the same law
  void set_running(bool running) override { rig_->tables_requested.store(running); }
  void laws_changed(const motor::ModulationLaw& a, const motor::ModulationLaw& b) override { rig_->request_laws(a, b); }
  [[nodiscard]] bool running() const override { return rig_->tables_running.load(); }
  [[nodiscard]] std::uint64_t faults() const override { return 0; }
  [[nodiscard]] std::string describe() const override { return "simulated tables"; }

 private:
  std::shared_ptr<SimRig> rig_;
};

/// No motors (a rig whose tables are driven elsewhere, or a replay).
class NoMotor final : public MotorBackend {
 public:
  void drive(double /*phi_a*/, double /*rate_a*/, double /*phi_b*/, double /*rate_b*/) override {}
  void set_running(bool running) override { running_ = running; }
  void laws_changed(const motor::ModulationLaw& /*a*/, const motor::ModulationLaw& /*b*/) override {}
  [[nodiscard]] bool running() const override { return running_; }
  [[nodiscard]] std::uint64_t faults() const override { return 0; }
  [[nodiscard]] std::string describe() const override { return "none"; }

 private:
  std::atomic<bool> running_{true};
};

}  // namespace twinspin::daemon
