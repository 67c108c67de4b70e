// The interfaces the daemon's threads drive: the simulator (sim_backend.h), a replay
// (replay_backend.h), and the rig's drivers, real or emulated (rig_backend.h).
#pragma once

#include <cstdint>
#include <string>

#include "fusion/gnss_fix.h"
#include "fusion/synced_sample.h"
#include "motor/modulation_law.h"

namespace twinspin::daemon {

/// Counters a sensor backend keeps for Health.
struct SensorCounters {
  std::uint64_t fifo_overflows_a = 0, fifo_overflows_b = 0;
  std::uint64_t bus_errors_a = 0, bus_errors_b = 0;
  std::uint64_t lost_counts_a = 0, lost_counts_b = 0;  // encoder counts lost
  std::uint64_t lost_events_a = 0, lost_events_b = 0;  // an IMU given up (and re-initialised while it runs)
};

/// Counters a motor backend keeps for Health.
struct MotorCounters {
  bool stalled = false;  // a table is stopped by a stall now
  std::uint64_t stalls = 0;
  std::uint64_t missed_steps = 0;  // microsteps not followed, at the stalls
};

/// Delivers synchronised samples on one time base.
class SensorBackend {
 public:
  virtual ~SensorBackend() = default;
  /// Blocks until the next sample (paced in real time where the backend is), fills it and
  /// its CLOCK_MONOTONIC acquisition time; false at the end of the data.
  virtual bool read(SyncedSample& sample, std::int64_t& stamp_ns) = 0;
  /// True when samples come as fast as they are consumed (virtual clock): the sensor
  /// thread then waits for queue space instead of dropping.
  [[nodiscard]] virtual bool virtual_clock() const = 0;
  /// A GNSS fix that came with the last sample read, on the samples' time base (a receiver
  /// inside the backend: the simulator's); false when none. Fixes from other programs
  /// come over the bus instead (the gnss_fix topic).
  virtual bool gnss(GnssFix& fix) {
    (void)fix;
    return false;
  }
  [[nodiscard]] virtual SensorCounters counters() const = 0;
  [[nodiscard]] virtual std::string describe() const = 0;
  /// Health.backend: twinspin.idl BACKEND_*.
  [[nodiscard]] virtual std::uint8_t kind() const = 0;
  /// Health.realtime: twinspin.idl REALTIME_* (the rig's sensor thread asks for it).
  [[nodiscard]] virtual std::uint8_t realtime() const { return 0; }
};

/// Drives the two tables.
class MotorBackend {
 public:
  virtual ~MotorBackend() = default;
  /// Called by the motor thread at its rate with the modulation law's targets (rad, rad/s).
  virtual void drive(double phi_a, double rate_a, double phi_b, double rate_b) = 0;
  /// Stop or start both tables; takes effect within one motor period.
  virtual void set_running(bool running) = 0;
  /// The motor thread changed the tables' laws (a calibration run's constant rate, back
  /// to the modulation); the targets of drive() continue from the angles where the change
  /// happened. A backend that follows drive() needs nothing; the simulator follows the law.
  virtual void laws_changed(const motor::ModulationLaw& a, const motor::ModulationLaw& b) = 0;
  [[nodiscard]] virtual bool running() const = 0;
  [[nodiscard]] virtual std::uint64_t faults() const = 0;
  /// Why the tables stopped on their own and cannot run again (a step generator whose
  /// GPIO chip vanished: motor/step_generator.h fault()); "" while they can. The motor
  /// thread treats it as it treats an exception from drive() or set_running().
  [[nodiscard]] virtual std::string fault() const { return {}; }
  [[nodiscard]] virtual MotorCounters counters() const { return {}; }
  [[nodiscard]] virtual std::string describe() const = 0;
};

/// What the fusion thread may ask of the tables (the motor thread implements it; tests
/// drive the simulator directly): a constant rate for an encoder calibration run, and
/// back to the modulation law. Both return at once; the change happens within a motor period.
class TableLaws {
 public:
  virtual ~TableLaws() = default;
  /// Both tables at `rate` (rad/s) from where they are.
  virtual void constant_rate(double rate) = 0;
  /// Both tables back on the configured modulation law (MODEL.md §1), from where they are.
  virtual void modulate() = 0;
};

/// CLOCK_MONOTONIC now, ns.
std::int64_t monotonic_ns();
/// CLOCK_REALTIME minus CLOCK_MONOTONIC now, ns: a monotonic stamp plus this is wall time.
std::int64_t realtime_offset_ns();

}  // namespace twinspin::daemon
